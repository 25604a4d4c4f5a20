// write_exr_patched (exr_io.h): unchanged chunks copied byte for byte, changed ones re-encoded,
// the source's attributes kept, unsuitable sources refused without writing.
#include "probe/io/codec.h"
#include "probe/io/exr_io.h"

#include "test_dir.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfTiledOutputFile.h>

#include <Imath/half.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace probe {
namespace {

using ExrPatch = probe::testing::TempDirTest;

// A probe-like image with an alpha channel the patch must keep, written by OpenEXR directly.
void write_source(const std::string& path, int w, int h, Imf::Compression compression, bool half,
                  std::vector<float>* alpha_out = nullptr) {
  Imf::Header header(w, h);
  header.compression() = compression;
  header.insert("owner", Imf::StringAttribute("a test"));
  const Imf::PixelType t = half ? Imf::HALF : Imf::FLOAT;
  for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
  for (const char* c : {"R", "G", "B"}) header.channels()[c].type = t;
  std::vector<float> planes[4];
  std::vector<Imath::half> halves[3];
  for (int c = 0; c < 4; ++c) {
    planes[c].resize(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) planes[c][static_cast<std::size_t>(y) * w + x] = 0.5f + c + 0.25f * x + 0.125f * y;
    if (c < 3) halves[c].assign(planes[c].begin(), planes[c].end());
  }
  Imf::FrameBuffer fb;
  const char* names[] = {"R", "G", "B", "A"};
  for (int c = 0; c < 4; ++c) {
    if (half && c < 3)
      fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves[c].data()), sizeof(Imath::half),
                                     sizeof(Imath::half) * w));
    else
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes[c].data()), sizeof(float),
                                     sizeof(float) * w));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(h);
  if (alpha_out) *alpha_out = planes[3];
}

TEST_F(ExrPatch, UnchangedRowsStayBitIdenticalAndChangedRowsTakeTheNewValues) {
  for (bool half : {true, false}) {
    const std::string src = path(half ? "src_half.exr" : "src_float.exr");
    const int w = 64, h = 100;  // ZIP: 16-row chunks, a partial last one
    write_source(src, w, h, Imf::ZIP_COMPRESSION, half);
    auto in = open_exr(src);
    Image img = read_all(*in);
    // Cut a few pixels in rows 20, 21 and 99 (chunks 1 and 6).
    for (int x = 10; x < 14; ++x)
      for (int y : {20, 21, 99})
        for (int c = 0; c < 3; ++c) img.at(c, x, y) = 0.0625f;
    img.meta.layout = "latlong";
    img.meta.nits_per_unit = 179.0;
    img.meta.lights_json = "{\"format\": \"probe-lights/1\"}";
    const std::string out = path(half ? "out_half.exr" : "out_float.exr");
    ASSERT_TRUE(write_exr_patched(out, src, img, {20, 21, 99}));
    auto back_src = open_exr(out);
    const Image back = read_all(*back_src);
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) ASSERT_EQ(back.at(c, x, y), img.at(c, x, y)) << c << " " << x << " " << y;
    EXPECT_EQ(back.meta.lights_json, img.meta.lights_json);
    EXPECT_EQ(*back.meta.layout, "latlong");
    EXPECT_DOUBLE_EQ(*back.meta.nits_per_unit, 179.0);
    EXPECT_EQ(back.meta.compression, "zip");
    EXPECT_EQ(back.meta.pixel_type, half ? "half" : "float");
    // The alpha channel and the source's own attribute survive.
    Imf::InputFile check(out.c_str());
    ASSERT_NE(check.header().channels().findChannel("A"), nullptr);
    const auto* owner = check.header().findTypedAttribute<Imf::StringAttribute>("owner");
    ASSERT_NE(owner, nullptr);
    EXPECT_EQ(owner->value(), "a test");
  }
}

TEST_F(ExrPatch, NoChangedRowsGivesTheSamePixelBytes) {
  const std::string src = path("src.exr");
  write_source(src, 40, 64, Imf::PIZ_COMPRESSION, true);
  auto in = open_exr(src);
  Image img = read_all(*in);
  const std::string out = path("out.exr");
  ASSERT_TRUE(write_exr_patched(out, src, img, {}));
  // Every chunk was copied: the files differ only in their headers, so the tails match.
  auto bytes = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(f), {});
  };
  const auto a = bytes(src), b = bytes(out);
  const std::size_t tail = 1000;
  ASSERT_GT(a.size(), tail);
  ASSERT_GT(b.size(), tail);
  EXPECT_TRUE(std::equal(a.end() - tail, a.end(), b.end() - tail));
}

TEST_F(ExrPatch, RefusesSourcesItCannotPatch) {
  Image img(32, 16);
  // A tiled file.
  {
    const std::string src = path("tiled.exr");
    Imf::Header header(32, 16);
    header.setTileDescription(Imf::TileDescription(16, 16));
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::HALF));
    std::vector<Imath::half> plane(32 * 16, Imath::half(1.0f));
    Imf::FrameBuffer fb;
    for (const char* c : {"R", "G", "B"})
      fb.insert(c, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(plane.data()), sizeof(Imath::half),
                              sizeof(Imath::half) * 32));
    Imf::TiledOutputFile file(src.c_str(), header);
    file.setFrameBuffer(fb);
    file.writeTiles(0, file.numXTiles() - 1, 0, file.numYTiles() - 1);
  }
  const std::string out = path("out.exr");
  EXPECT_FALSE(write_exr_patched(out, path("tiled.exr"), img, {1}));
  EXPECT_FALSE(std::filesystem::exists(out));
  // Not an EXR, and a size that differs from the image.
  std::ofstream(path("text.exr")) << "not an image";
  EXPECT_FALSE(write_exr_patched(out, path("text.exr"), img, {1}));
  write_source(path("big.exr"), 64, 16, Imf::ZIP_COMPRESSION, true);
  EXPECT_FALSE(write_exr_patched(out, path("big.exr"), img, {1}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Regression: a DWAB source (Blender's default) made write_exr_patched throw "cannot decode EXR
// chunk 0"; lossy sources are now declined, with the reason, so the caller writes the whole image.
TEST_F(ExrPatch, DeclinesLossyCompressionsWithTheReason) {
  const struct {
    Imf::Compression compression;
    bool half;
    const char* why;
  } cases[] = {{Imf::DWAB_COMPRESSION, true, "dwab compression is lossy for its half channels"},
               {Imf::DWAA_COMPRESSION, false, "dwaa compression is lossy for its float channels"},
               {Imf::B44_COMPRESSION, true, "b44 compression is lossy"},
               {Imf::B44A_COMPRESSION, true, "b44a compression is lossy"},
               {Imf::PXR24_COMPRESSION, false, "pxr24 compression is lossy for its float channels"}};
  for (const auto& k : cases) {
    const std::string src = path("lossy.exr"), out = path("out.exr");
    write_source(src, 64, 64, k.compression, k.half);
    auto in = open_exr(src);
    Image img = read_all(*in);
    img.at(0, 3, 3) = 0.0f;
    std::string why;
    EXPECT_FALSE(write_exr_patched(out, src, img, {3}, &why)) << k.why;
    EXPECT_NE(why.find(k.why), std::string::npos) << why;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

// The exact ones are patched, the changed pixel taking its new value (pxr24 on half too); b44 on
// float is exact, but a chunk re-encoded through the core library read back wrong (6.875 for
// 5.5 in a float R channel), so b44 is declined.
TEST_F(ExrPatch, PatchesExactCompressions) {
  std::string why;
  write_source(path("b44.exr"), 64, 64, Imf::B44_COMPRESSION, false);
  auto b44 = open_exr(path("b44.exr"));
  EXPECT_FALSE(write_exr_patched(path("out.exr"), path("b44.exr"), read_all(*b44), {40}, &why));
  EXPECT_NE(why.find("b44 chunks are not re-encoded"), std::string::npos) << why;
  for (auto [compression, half] : {std::pair{Imf::PXR24_COMPRESSION, true}, std::pair{Imf::NO_COMPRESSION, false},
                                   std::pair{Imf::PIZ_COMPRESSION, true}, std::pair{Imf::RLE_COMPRESSION, false},
                                   std::pair{Imf::ZIPS_COMPRESSION, true}, std::pair{Imf::PIZ_COMPRESSION, false}}) {
    const std::string src = path("exact.exr"), out = path("out.exr");
    write_source(src, 64, 64, compression, half);
    auto in = open_exr(src);
    Image img = read_all(*in);
    img.at(1, 5, 40) = 0.25f;
    ASSERT_TRUE(write_exr_patched(out, src, img, {40}, &why)) << why;
    auto back_src = open_exr(out);
    const Image back = read_all(*back_src);
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 64 * 64; ++i) ASSERT_EQ(back.plane(c)[i], img.plane(c)[i]) << compression << " " << i;
    std::filesystem::remove(out);
  }
}

}  // namespace
}  // namespace probe
