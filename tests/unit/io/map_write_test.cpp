// The output map's patch-or-write decision (probe/io/map_write.h), the same for every tool.
#include "probe/io/map_write.h"

#include "probe/io/image_io.h"
#include "test_dir.h"

#include <gtest/gtest.h>

namespace probe {
namespace {

class MapWriteTest : public testing::TempDirTest {
 protected:
  // A zip-compressed half EXR, read back as a tool reads its input.
  Image input(std::string* file) {
    Image img(16, 8);
    for (int ch = 0; ch < 3; ++ch)
      for (std::size_t i = 0; i < img.pixel_count(); ++i) img.plane(ch)[i] = 0.5f + 0.01f * static_cast<float>(i % 7);
    *file = path("in.exr");
    write_image(*file, img, WriteOptions{});
    return read_image(*file, ReadOptions{});
  }
  MapWrite write(const std::string& target, const std::string& source, Image img, const MapWriteOptions& o) {
    img.plane(0)[3] = 2.0f;  // row 0 changed
    AtomicOutput out(path(target));
    const MapWrite w = write_map(out, path(target), source, img, {0}, o, "cut pixels", Diagnostics{});
    out.commit();
    return w;
  }
};

TEST_F(MapWriteTest, AnExactEXRInputIsPatched) {
  std::string in;
  const Image img = input(&in);
  const MapWrite w = write("out.exr", in, img, MapWriteOptions{});
  EXPECT_EQ(w.mode, "patched");
  EXPECT_EQ(w.compression, "zip");
  EXPECT_FLOAT_EQ(read_image(path("out.exr"), ReadOptions{}).plane(0)[3], 2.0f);
}

TEST_F(MapWriteTest, AnRgbeInputIsPatchedIntoRgbe) {
  std::string exr;
  const Image exr_img = input(&exr);
  const std::string in = path("in.hdr");
  write_image(in, exr_img, WriteOptions{});
  const Image img = read_image(in, ReadOptions{});
  MapWrite w = write("out.hdr", in, img, MapWriteOptions{});
  EXPECT_EQ(w.mode, "patched");
  EXPECT_EQ(w.compression, "");
  EXPECT_NEAR(read_image(path("out.hdr"), ReadOptions{}).plane(0)[3], 2.0f, 2.0f / 256);  // RGBE's quantum
  w = write("out.pfm", in, img, MapWriteOptions{});
  EXPECT_EQ(w.mode, "whole");
  EXPECT_EQ(w.reason, "the output is neither EXR nor RGBE");
}

TEST_F(MapWriteTest, WrittenWholeAndSaysWhy) {
  std::string in;
  const Image img = input(&in);
  MapWriteOptions f;
  f.float_out = true;
  MapWrite w = write("float.exr", in, img, f);
  EXPECT_EQ(w.mode, "whole");
  EXPECT_EQ(w.reason, "--float");
  EXPECT_EQ(read_image(path("float.exr"), ReadOptions{}).meta.pixel_type, "float");
  w = write("out.hdr", in, img, MapWriteOptions{});
  EXPECT_EQ(w.mode, "whole");
  EXPECT_EQ(w.reason, "the input is not RGBE");
  EXPECT_EQ(w.compression, "");
  w = write("stdin.exr", "-", img, MapWriteOptions{});
  EXPECT_EQ(w.reason, "the input is standard input");
  MapWriteOptions baked;
  baked.half_holds_values = false;  // a whole write of a baked disk is float
  Image hdr = img;
  hdr.meta.format = "rgbe";
  w = write("baked.exr", in, hdr, baked);
  EXPECT_EQ(w.reason, "the input is not EXR");
  EXPECT_EQ(read_image(path("baked.exr"), ReadOptions{}).meta.pixel_type, "float");
}

}  // namespace
}  // namespace probe
