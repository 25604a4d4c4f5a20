#include "probe/io/exr_io.h"

#include "probe/core/error.h"
#include "shared_probe.h"
#include "test_dir.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfTiledOutputFile.h>
#include <ImfStringAttribute.h>

#include <Imath/half.h>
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

// Regression: a float DWAB write of a probe with its sun (values above 65504) read back Inf,
// which every tool then refused (exit 65).
TEST(ExrIo, DwaSwitchesToZipAboveHalfRange) {
  const std::string f = probe::testing::test_dir() + "/sun.exr";
  Image img = ramp(40, 40);
  img.at(0, 7, 9) = 4.0e5f;
  for (bool half : {true, false}) {
    WriteOptions opt;
    opt.half = half;
    opt.compression = "dwab";
    const auto notes = write_exr(f, img, opt);
    ASSERT_FALSE(notes.empty());
    EXPECT_NE(notes.back().find("dwab keeps R, G, B in: wrote zip instead"), std::string::npos) << notes.back();
    auto src = open_exr(f);
    EXPECT_EQ(src->meta().compression, "zip");
    EXPECT_EQ(src->meta().pixel_type, "float");
    EXPECT_EQ(read_all(*src).at(0, 7, 9), 4.0e5f);
  }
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

// Regression: luminance/chroma files (RgbaOutputFile WRITE_YC) were refused with "luminance/chroma
// (RY, BY) EXR is not supported" (exit 65) by every tool.
TEST(ExrIo, LumaChromaReadsAsRgb) {
  const std::string f = probe::testing::test_dir() + "/yc.exr";
  const int w = 16, h = 8;
  std::vector<Imf::Rgba> px(w * h, Imf::Rgba(2.0f, 1.0f, 0.5f, 1.0f));
  for (int x = 0; x < w; ++x) px[3 * w + x] = Imf::Rgba(100.0f, 120.0f, 140.0f, 1.0f);  // a bright row
  for (auto [channels, compression] : {std::pair{Imf::WRITE_YC, Imf::PIZ_COMPRESSION},
                                       std::pair{Imf::WRITE_YCA, Imf::DWAB_COMPRESSION}}) {
    {
      Imf::Header header(w, h);
      header.compression() = compression;
      Imf::RgbaOutputFile out(f.c_str(), header, channels);
      out.setFrameBuffer(px.data(), 1, w);
      out.writePixels(h);
    }
    auto src = open_exr(f);
    EXPECT_EQ(src->meta().pixel_type, "half");
    EXPECT_EQ(src->meta().alpha_ignored, channels == Imf::WRITE_YCA);
    const Image img = read_all(*src);
    // Why 1 %: Y, RY and BY are halves (≈ 0.05 % each) and dwab quantises them; the chroma is
    // rebuilt from a 2×2 subsampling, exact on a flat colour away from the bright row's edges.
    const double want[3] = {2.0, 1.0, 0.5};
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(c, 5, 7), want[c], 0.01 * want[c]);
    // The bright row's luminance survives (Y is not subsampled), to the same 1 %.
    const double y_in = 0.2126 * 100 + 0.7152 * 120 + 0.0722 * 140;
    const double y_out = 0.2126 * img.at(0, 5, 3) + 0.7152 * img.at(1, 5, 3) + 0.0722 * img.at(2, 5, 3);
    EXPECT_NEAR(y_out, y_in, 0.01 * y_in);
  }
}

// Full-resolution Y, RY, BY in ZIP: the core ZIP reader must leave it to RgbaInputFile, or it
// would read Y alone as grey.
TEST(ExrIo, UnsubsampledLumaChromaZipIsNotGrey) {
  const std::string f = probe::testing::test_dir() + "/yc.exr";
  const int w = 8, h = 4;
  Imf::Header hd(w, h);
  hd.compression() = Imf::ZIP_COMPRESSION;
  for (const char* c : {"Y", "RY", "BY"}) hd.channels().insert(c, Imf::Channel(Imf::HALF));
  // (R, G, B) = (2, 1, 0.5) with Rec.709 weights: Y = 1.0479, RY = R/Y − 1, BY = B/Y − 1.
  const float y = 0.2126f * 2.0f + 0.7152f * 1.0f + 0.0722f * 0.5f;
  std::vector<Imath::half> planes[3] = {std::vector<Imath::half>(w * h, Imath::half(y)),
                                        std::vector<Imath::half>(w * h, Imath::half(2.0f / y - 1.0f)),
                                        std::vector<Imath::half>(w * h, Imath::half(0.5f / y - 1.0f))};
  Imf::FrameBuffer fb;
  const char* names[3] = {"Y", "RY", "BY"};
  for (int c = 0; c < 3; ++c)
    fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(planes[c].data()), sizeof(Imath::half),
                                   sizeof(Imath::half) * w));
  {
    Imf::OutputFile out(f.c_str(), hd);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  auto src = open_exr(f);
  const Image img = read_all(*src);
  // Why 1 %: Y, RY, BY are halves (≈ 0.05 % each), well inside.
  const double want[3] = {2.0, 1.0, 0.5};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(c, 3, 2), want[c], 0.01 * want[c]) << c;
}

TEST(ExrIo, LuminanceOnlyFromRgbaOutputFileIsGreyLuminance) {
  const std::string f = probe::testing::test_dir() + "/y.exr";
  std::vector<Imf::Rgba> px(8 * 4, Imf::Rgba(2.0f, 1.0f, 0.5f, 1.0f));
  {
    Imf::RgbaOutputFile out(f.c_str(), 8, 4, Imf::WRITE_Y);
    out.setFrameBuffer(px.data(), 1, 8);
    out.writePixels(4);
  }
  auto src = open_exr(f);
  const Image img = read_all(*src);
  // Why 0.1 %: Y is a half (2^-11 ≈ 0.05 % relative).
  const double y = 0.2126 * 2.0 + 0.7152 * 1.0 + 0.0722 * 0.5;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(c, 3, 2), y, 0.001 * y);
}

// exr_compression_exact's claims, measured: every compression and precision, written by OpenEXR
// and read back, is bit-exact exactly when the predicate says so.
TEST(ExrIo, CompressionExactnessMatchesAWriteAndReadBack) {
  const std::string dir = probe::testing::test_dir();
  Image img(64, 64);
  // Noise over 12 stops with full mantissas: no lossy codec keeps all of it.
  std::uint32_t state = 12345u;
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        state = state * 1664525u + 1013904223u;
        const float v = std::ldexp(1.0f + (state >> 8) / 16777216.0f, static_cast<int>(state % 12) - 6);
        img.at(c, x, y) = static_cast<float>(Imath::half(v));  // representable in either type
      }
  for (const char* comp : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"})
    for (bool half : {true, false}) {
      Image in = img;
      if (!half)  // float: use the bits half cannot hold
        for (int i = 0; i < 64 * 64; ++i) in.plane(0)[i] *= 1.0f + 1e-6f * static_cast<float>(i % 97);
      const std::string f = dir + "/" + comp + (half ? "_h" : "_f") + ".exr";
      WriteOptions opt;
      opt.half = half;
      opt.compression = comp;
      write_exr(f, in, opt);
      auto src = open_exr(f);
      const Image back = read_all(*src);
      bool same = true;
      for (int c = 0; c < 3 && same; ++c)
        for (int i = 0; i < 64 * 64 && same; ++i) same = back.plane(c)[i] == in.plane(c)[i];
      EXPECT_EQ(same, exr_compression_exact(comp, half ? "half" : "float")) << comp << (half ? " half" : " float");
    }
}

TEST(ExrIo, RewriteCompressionIsTheInputsWhenExactElseZip) {
  ImageMeta m;
  m.format = "openexr";
  m.pixel_type = "half";
  m.compression = "piz";
  EXPECT_EQ(exr_rewrite_compression(m), "piz");
  m.compression = "dwab";
  EXPECT_EQ(exr_rewrite_compression(m), "zip");
  m.compression = "b44";
  EXPECT_EQ(exr_rewrite_compression(m), "zip");
  m.pixel_type = "float";
  EXPECT_EQ(exr_rewrite_compression(m), "b44");
  m.compression = "pxr24";
  EXPECT_EQ(exr_rewrite_compression(m), "zip");
  m.format = "rgbe";  // Radiance "rle" is not EXR's
  m.compression = "rle";
  EXPECT_EQ(exr_rewrite_compression(m), "zip");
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

// Regression: a file with a subsampled channel gave OpenEXR's own exception text (exit 70).
TEST(ExrIo, SubsampledChannelIsDataErrorNamingIt) {
  const std::string f = probe::testing::test_dir() + "/s.exr";
  const int w = 8, h = 4;
  Imf::Header hd(w, h);
  hd.channels().insert("R", Imf::Channel(Imf::FLOAT));
  hd.channels().insert("G", Imf::Channel(Imf::FLOAT));
  hd.channels().insert("B", Imf::Channel(Imf::FLOAT, 2, 2));
  {
    Imf::OutputFile out(f.c_str(), hd);
    std::vector<float> full(static_cast<std::size_t>(w) * h, 1.0f), half(static_cast<std::size_t>(w / 2) * (h / 2), 1.0f);
    Imf::FrameBuffer fb;
    for (const char* c : {"R", "G"}) fb.insert(c, Imf::Slice::Make(Imf::FLOAT, full.data(), Imath::V2i(0, 0), w, h));
    fb.insert("B", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(half.data()), sizeof(float), sizeof(float) * (w / 2), 2, 2));
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  try {
    read_all(*open_exr(f));
    FAIL() << "a subsampled channel was read";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("channel B is subsampled (x 2, y 2)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace probe
