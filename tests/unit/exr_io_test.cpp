#include "probe/exr_io.h"

#include "probe/error.h"
#include "shared_probe.h"
#include "test_dir.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfTiledOutputFile.h>
#include <ImfStringAttribute.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace probe {
namespace {

Image ramp(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(c, x, y) = 0.25f * (c + 1) + x + 100.0f * y;
  return img;
}

TEST(ExrIo, FloatRoundTripIsExactAndKeepsMetadata) {
  const std::string f = probe::testing::test_dir() + "/a.exr";
  Image img = ramp(37, 300);  // 300 rows: several strips, a partial last one
  img.meta.layout = "latlong";
  img.meta.orientation_deg = 12.5;
  img.meta.nits_per_unit = 250.0;
  img.meta.extra["capDate"] = "2024:06:01 12:00:00";
  img.meta.extra["latitude"] = "53.25";
  WriteOptions opt;
  opt.half = false;
  EXPECT_TRUE(write_exr(f, img, opt).empty());
  auto src = open_exr(f);
  Image back = read_all(*src);
  ASSERT_EQ(back.width(), 37);
  ASSERT_EQ(back.height(), 300);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i) ASSERT_EQ(back.plane(c)[i], img.plane(c)[i]);
  EXPECT_EQ(*back.meta.layout, "latlong");
  EXPECT_DOUBLE_EQ(*back.meta.orientation_deg, 12.5);
  EXPECT_DOUBLE_EQ(*back.meta.nits_per_unit, 250.0);
  EXPECT_EQ(back.meta.extra["capDate"], "2024:06:01 12:00:00");
  EXPECT_EQ(back.meta.extra["latitude"], "53.25");
  EXPECT_EQ(back.meta.compression, "zip");
  EXPECT_EQ(back.meta.pixel_type, "float");
}

TEST(ExrIo, HalfSwitchesToFloatAboveHalfRange) {
  // Regression: a sun of 1e6 written as half would become Inf.
  const std::string f = probe::testing::test_dir() + "/sun.exr";
  Image img(4, 2);
  img.at(1, 2, 1) = 1.0e6f;
  const auto notes = write_exr(f, img, WriteOptions{});
  ASSERT_EQ(notes.size(), 1u);
  auto src = open_exr(f);
  EXPECT_EQ(src->meta().pixel_type, "float");
  Image back = read_all(*src);
  EXPECT_EQ(back.at(1, 2, 1), 1.0e6f);
}

TEST(ExrIo, HalfRoundTripWithinHalfPrecision) {
  const std::string f = probe::testing::test_dir() + "/h.exr";
  Image img = ramp(8, 4);
  WriteOptions opt;
  opt.compression = "piz";
  write_exr(f, img, opt);
  Image back = read_all(*open_exr(f));
  // Why 2^-11: half has an 11-bit significand, so rounding is within half an ulp of 2^-10.
  for (std::size_t i = 0; i < img.pixel_count(); ++i)
    EXPECT_NEAR(back.plane(0)[i], img.plane(0)[i], img.plane(0)[i] * std::ldexp(1.0, -11));
  EXPECT_EQ(back.meta.compression, "piz");
}

TEST(ExrIo, TiledMipmappedGivesTopLevel) {
  const std::string f = probe::testing::test_dir() + "/t.exr";
  const int w = 64, h = 32;
  Imf::Header hd(w, h);
  hd.channels().insert("R", Imf::Channel(Imf::FLOAT));
  hd.channels().insert("G", Imf::Channel(Imf::FLOAT));
  hd.channels().insert("B", Imf::Channel(Imf::FLOAT));
  hd.setTileDescription(Imf::TileDescription(16, 16, Imf::MIPMAP_LEVELS));
  {
    Imf::TiledOutputFile out(f.c_str(), hd);
    for (int level = 0; level < out.numLevels(); ++level) {
      const int lw = out.levelWidth(level), lh = out.levelHeight(level);
      std::vector<float> px(static_cast<std::size_t>(lw) * lh, static_cast<float>(level + 1));
      Imf::FrameBuffer fb;
      for (const char* c : {"R", "G", "B"})
        fb.insert(c, Imf::Slice::Make(Imf::FLOAT, px.data(), Imath::V2i(0, 0), lw, lh));
      out.setFrameBuffer(fb);
      out.writeTiles(0, out.numXTiles(level) - 1, 0, out.numYTiles(level) - 1, level);
    }
  }
  Image back = read_all(*open_exr(f));
  ASSERT_EQ(back.width(), w);
  ASSERT_EQ(back.height(), h);
  EXPECT_EQ(back.at(2, 63, 31), 1.0f);
}

void write_part(Imf::MultiPartOutputFile& file, int index, float value) {
  Imf::OutputPart part(file, index);
  const int w = part.header().dataWindow().max.x + 1;
  std::vector<float> px(static_cast<std::size_t>(w) * 2, value);
  Imf::FrameBuffer fb;
  for (auto it = part.header().channels().begin(); it != part.header().channels().end(); ++it)
    fb.insert(it.name(), Imf::Slice::Make(Imf::FLOAT, px.data(), Imath::V2i(0, 0), w, 2));
  part.setFrameBuffer(fb);
  part.writePixels(2);
}

TEST(ExrIo, MultiPartTakesFirstRgbPartOrTheOneAsked) {
  const std::string f = probe::testing::test_dir() + "/m.exr";
  std::vector<Imf::Header> headers(3, Imf::Header(4, 2));
  headers[0].channels().insert("Z", Imf::Channel(Imf::FLOAT));
  for (int p = 1; p < 3; ++p)
    for (const char* c : {"R", "G", "B"}) headers[p].channels().insert(c, Imf::Channel(Imf::FLOAT));
  for (int p = 0; p < 3; ++p) {
    headers[p].setName("part" + std::to_string(p));
    headers[p].setType(Imf::SCANLINEIMAGE);
  }
  {
    Imf::MultiPartOutputFile out(f.c_str(), headers.data(), 3);
    for (int p = 0; p < 3; ++p) write_part(out, p, static_cast<float>(p));
  }
  EXPECT_EQ(read_all(*open_exr(f)).at(0, 0, 0), 1.0f);
  EXPECT_EQ(read_all(*open_exr(f, 2)).at(0, 0, 0), 2.0f);
  EXPECT_THROW(open_exr(f, 3), UsageError);
}

TEST(ExrIo, LuminanceOnlyGivesGrey) {
  const std::string f = probe::testing::test_dir() + "/y.exr";
  Imf::Header hd(4, 2);
  hd.channels().insert("Y", Imf::Channel(Imf::FLOAT));
  hd.setType(Imf::SCANLINEIMAGE);
  {
    Imf::MultiPartOutputFile out(f.c_str(), &hd, 1);
    write_part(out, 0, 3.0f);
  }
  auto src = open_exr(f);
  EXPECT_EQ(src->meta().source_channels, 1);
  Image img = read_all(*src);
  EXPECT_EQ(img.at(0, 1, 1), 3.0f);
  EXPECT_EQ(img.at(2, 1, 1), 3.0f);
}

TEST(ExrIo, TruncatedFileIsDataError) {
  const std::string dir = probe::testing::test_dir();
  Image img = ramp(512, 256);
  write_exr(dir + "/full.exr", img, WriteOptions{});
  std::ifstream in(dir + "/full.exr", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/half.exr", std::ios::binary).write(bytes.data(), bytes.size() / 2);
  try {
    auto src = open_exr(dir + "/half.exr");
    read_all(*src);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("half.exr"), std::string::npos);
  }
}

// The file at `path` with its data window's max.x (image width - 1, min.x being 0) set to max_x.
void set_data_window_max_x(const std::string& path, int max_x) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string key("dataWindow\0box2i\0", 17);
  const auto at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  f.seekp(static_cast<std::streamoff>(at + key.size() + 4 + 8));  // size, then min.x, min.y
  f.write(reinterpret_cast<const char*>(&max_x), 4);              // little endian, as EXR
}

TEST(ExrIo, HugeDataWindowIsDataErrorAtOpen) {
  // Regression: a data window claiming 2^21 columns was opened, and its first strip allocated.
  const std::string dir = probe::testing::test_dir();
  write_exr(dir + "/wide.exr", ramp(8, 4), WriteOptions{});
  set_data_window_max_x(dir + "/wide.exr", (1 << 21) - 1);
  try {
    open_exr(dir + "/wide.exr");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("2097152 x 4 pixels is too large"), std::string::npos) << e.what();
  }
  // The largest width allowed still opens (the data is another matter).
  write_exr(dir + "/edge.exr", ramp(8, 4), WriteOptions{});
  set_data_window_max_x(dir + "/edge.exr", (1 << 20) - 1);
  EXPECT_EQ(open_exr(dir + "/edge.exr")->width(), 1 << 20);
}

TEST(ExrIo, RealCubeStripReadsWithEnvmapAttribute) {
  const std::string p = probe::testing::shared_probe("openexr-images_KernerEnvCube.exr");
  PROBE_SKIP_WITHOUT(p);
  auto src = open_exr(p);
  EXPECT_EQ(src->width(), 256);
  EXPECT_EQ(src->height(), 1536);
  ASSERT_TRUE(src->meta().layout);
  EXPECT_EQ(*src->meta().layout, "cube");
}

}  // namespace
}  // namespace probe
