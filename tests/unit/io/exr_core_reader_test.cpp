// ExrCoreReader (the core-API + libdeflate ZIP path) against ExrSource (the C++ path): the same
// floats bit for bit, the same metadata, and a DataError naming the row for damaged files.
#include "io/exr_core_reader.h"  // private header (libprobe/src)

#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "env_guard.h"
#include "test_dir.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>
#include <Imath/half.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

namespace probe {
namespace {

using probe::testing::EnvGuard;

// Several decoding threads, so the threaded hand-out is what is tested (the default is 1).
class ExrCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    saved_threads_ = Imf::globalThreadCount();
    set_exr_threads(3);
  }
  void TearDown() override { Imf::setGlobalThreadCount(saved_threads_); }

 private:
  int saved_threads_ = 0;
};

// Values that exercise every byte of a half: signs, subnormals, large and small exponents.
Image pattern(int w, int h, unsigned seed) {
  Image img(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // A smooth part (compresses) plus noise at a scale that varies along the row.
        const float smooth = 0.5f * (c + 1) + 0.01f * x + 0.1f * y;
        img.at(c, x, y) = smooth + u(rng) * std::ldexp(1.0f, (x % 40) - 25);
      }
  return img;
}

// Reads all rows in strips of the given sizes (cycled), whatever the reader prefers.
Image read_in_strips(RowSource& src, const std::vector<int>& sizes) {
  Image img = Image::uninitialized(src.width(), src.height());
  img.meta = src.meta();
  const std::size_t w = static_cast<std::size_t>(src.width());
  for (std::size_t i = 0; src.next_row() < src.height(); ++i) {
    const int y = src.next_row();
    const int n = std::min(sizes[i % sizes.size()], src.height() - y);
    src.read_rows(n, img.plane(0) + y * w, img.plane(1) + y * w, img.plane(2) + y * w);
  }
  return img;
}

bool same_bits(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height()) return false;
  for (int c = 0; c < 3; ++c)
    if (std::memcmp(a.plane(c), b.plane(c), sizeof(float) * a.pixel_count()) != 0) return false;
  return true;
}

// Opens f both ways, checks which reader each is, and returns {C++ path, core path}.
std::pair<std::unique_ptr<RowSource>, std::unique_ptr<RowSource>> open_both(const std::string& f) {
  std::unique_ptr<RowSource> old_path, new_path;
  {
    EnvGuard off("0");
    old_path = open_exr(f);
  }
  {
    EnvGuard on(nullptr);
    new_path = open_exr(f);
  }
  EXPECT_EQ(dynamic_cast<ExrCoreReader*>(old_path.get()), nullptr);
  EXPECT_NE(dynamic_cast<ExrCoreReader*>(new_path.get()), nullptr);
  return {std::move(old_path), std::move(new_path)};
}

void expect_same_meta(const ImageMeta& a, const ImageMeta& b) {
  EXPECT_EQ(a.format, b.format);
  EXPECT_EQ(a.layout, b.layout);
  EXPECT_EQ(a.orientation_deg, b.orientation_deg);
  EXPECT_EQ(a.compression, b.compression);
  EXPECT_EQ(a.pixel_type, b.pixel_type);
  EXPECT_EQ(a.source_channels, b.source_channels);
  EXPECT_EQ(a.alpha_ignored, b.alpha_ignored);
  EXPECT_EQ(a.extra, b.extra);
}

void expect_identical(const std::string& f) {
  auto [old_path, new_path] = open_both(f);
  ASSERT_TRUE(old_path && new_path);
  ASSERT_EQ(new_path->width(), old_path->width());
  ASSERT_EQ(new_path->height(), old_path->height());
  EXPECT_EQ(new_path->preferred_strip(), old_path->preferred_strip());
  expect_same_meta(new_path->meta(), old_path->meta());
  const Image want = read_all(*old_path);
  const Image got = read_all(*new_path);
  EXPECT_TRUE(same_bits(want, got)) << f;
  // Strips that start and end inside a block: partial blocks must land on the right rows.
  EnvGuard on(nullptr);
  auto again = open_exr(f);
  EXPECT_TRUE(same_bits(want, read_in_strips(*again, {7, 1, 23, 16, 40}))) << f;
}

std::vector<unsigned char> slurp(const std::string& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::string& f, const std::vector<unsigned char>& bytes) {
  std::ofstream out(f, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Reads every row of f through the core path, expecting a DataError that names a row.
void expect_data_error(const std::string& f) {
  EnvGuard on(nullptr);
  try {
    auto src = open_exr(f);
    read_all(*src);
    ADD_FAILURE() << f << ": no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST_F(ExrCoreTest, HalfAndFloatZipAndZipsMatchTheCppPathBitForBit) {
  const std::string dir = probe::testing::test_dir();
  struct Size {
    int w, h;
  };
  for (const Size s : {Size{37, 301}, Size{1, 1}, Size{4096, 17}, Size{5, 16}, Size{64, 33}})
    for (const bool half : {true, false})
      for (const char* compression : {"zip", "zips"}) {
        const std::string f = dir + "/" + std::to_string(s.w) + "x" + std::to_string(s.h) +
                              (half ? "_half_" : "_float_") + compression + ".exr";
        Image img = pattern(s.w, s.h, 7u * s.w + s.h);
        img.meta.layout = "latlong";
        img.meta.extra["capDate"] = "2024:06:01 12:00:00";
        WriteOptions opt;
        opt.half = half;
        opt.compression = compression;
        write_exr(f, img, opt);
        expect_identical(f);
      }
}

// Writes a half RGB(A) file through the C++ API with a chosen data window and line order.
void write_custom(const std::string& f, const Imath::Box2i& dw, Imf::Compression compression,
                  Imf::LineOrder order, bool alpha, Imf::PixelType g_type = Imf::HALF) {
  const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(99, 99));
  Imf::Header h(display, dw);
  h.compression() = compression;
  h.lineOrder() = order;
  const int w = dw.max.x - dw.min.x + 1;
  const int rows = dw.max.y - dw.min.y + 1;
  const char* names[4] = {"R", "G", "B", "A"};
  const int channels = alpha ? 4 : 3;
  for (int c = 0; c < channels; ++c)
    h.channels().insert(names[c], Imf::Channel(c == 1 ? g_type : Imf::HALF));
  std::vector<Imath::half> halves(static_cast<std::size_t>(w) * rows * channels);
  std::vector<float> floats(static_cast<std::size_t>(w) * rows);
  for (std::size_t i = 0; i < halves.size(); ++i) halves[i] = 0.001f * static_cast<float>(i % 9973);
  for (std::size_t i = 0; i < floats.size(); ++i) floats[i] = 1e-7f * static_cast<float>(i * i);
  Imf::FrameBuffer fb;
  for (int c = 0; c < channels; ++c) {
    Imath::half* base = halves.data() + static_cast<std::size_t>(c) * w * rows;
    if (c == 1 && g_type == Imf::FLOAT)
      fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, floats.data(), dw.min, w, rows,
                                           sizeof(float), sizeof(float) * w));
    else
      fb.insert(names[c], Imf::Slice::Make(Imf::HALF, base, dw.min, w, rows, sizeof(Imath::half),
                                           sizeof(Imath::half) * w));
  }
  Imf::OutputFile out(f.c_str(), h);
  out.setFrameBuffer(fb);
  out.writePixels(rows);
}

TEST_F(ExrCoreTest, DataWindowOffsetAlphaMixedTypesAndDecreasingY) {
  const std::string dir = probe::testing::test_dir();
  const Imath::Box2i dw(Imath::V2i(-3, 5), Imath::V2i(41, 77));  // 45 × 73, starts at y = 5
  write_custom(dir + "/offset.exr", dw, Imf::ZIP_COMPRESSION, Imf::INCREASING_Y, false);
  expect_identical(dir + "/offset.exr");
  write_custom(dir + "/offset_zips.exr", dw, Imf::ZIPS_COMPRESSION, Imf::INCREASING_Y, false);
  expect_identical(dir + "/offset_zips.exr");
  write_custom(dir + "/alpha.exr", dw, Imf::ZIP_COMPRESSION, Imf::INCREASING_Y, true);
  expect_identical(dir + "/alpha.exr");
  write_custom(dir + "/mixed.exr", dw, Imf::ZIP_COMPRESSION, Imf::INCREASING_Y, true, Imf::FLOAT);
  expect_identical(dir + "/mixed.exr");
  write_custom(dir + "/decreasing.exr", dw, Imf::ZIP_COMPRESSION, Imf::DECREASING_Y, false);
  expect_identical(dir + "/decreasing.exr");
}

TEST_F(ExrCoreTest, EveryHalfBitPatternConvertsAsImathDoes) {
  // All 65536 halves, NaN payloads and Infs included, as a 256 × 256 luminance (Y) image.
  const std::string f = probe::testing::test_dir() + "/all_halves.exr";
  Imf::Header h(256, 256);
  h.compression() = Imf::ZIP_COMPRESSION;
  h.channels().insert("Y", Imf::Channel(Imf::HALF));
  std::vector<Imath::half> v(65536);
  for (int i = 0; i < 65536; ++i) v[i].setBits(static_cast<std::uint16_t>(i));
  Imf::FrameBuffer fb;
  fb.insert("Y", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(v.data()), sizeof(Imath::half),
                            sizeof(Imath::half) * 256));
  {
    Imf::OutputFile out(f.c_str(), h);
    out.setFrameBuffer(fb);
    out.writePixels(256);
  }
  expect_identical(f);
}

TEST_F(ExrCoreTest, EnvironmentZeroSelectsTheCppPath) {
  const std::string f = probe::testing::test_dir() + "/a.exr";
  write_exr(f, pattern(8, 8, 1), WriteOptions{});
  EnvGuard off("0");
  EXPECT_EQ(dynamic_cast<ExrCoreReader*>(open_exr(f).get()), nullptr);
}

TEST_F(ExrCoreTest, OtherCompressionsKeepTheCppPath) {
  const std::string f = probe::testing::test_dir() + "/piz.exr";
  WriteOptions opt;
  opt.compression = "piz";
  write_exr(f, pattern(8, 8, 1), opt);
  EnvGuard on(nullptr);
  EXPECT_EQ(dynamic_cast<ExrCoreReader*>(open_exr(f).get()), nullptr);
}

TEST_F(ExrCoreTest, FileTruncatedAtHalfGivesDataErrorNamingARow) {
  const std::string dir = probe::testing::test_dir();
  const std::string f = dir + "/whole.exr";
  write_exr(f, pattern(300, 200, 3), WriteOptions{});
  std::vector<unsigned char> bytes = slurp(f);
  bytes.resize(bytes.size() / 2);
  const std::string cut = dir + "/cut.exr";
  spit(cut, bytes);
  EnvGuard on(nullptr);
  auto src = open_exr(cut);
  ASSERT_NE(dynamic_cast<ExrCoreReader*>(src.get()), nullptr);
  try {
    read_all(*src);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("row "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
  }
}

TEST_F(ExrCoreTest, FlippedBytesInChunkDataGiveDataError) {
  const std::string dir = probe::testing::test_dir();
  const std::string f = dir + "/whole.exr";
  write_exr(f, pattern(300, 200, 5), WriteOptions{});
  const std::vector<unsigned char> good = slurp(f);
  {
    EnvGuard on(nullptr);
    auto src = open_exr(f);  // the undamaged file reads
    read_all(*src);
  }
  // Flip bytes only in the chunks (their headers and data), after the header and the offset
  // table. 200 rows of ZIP are 13 chunks, so the table is 13 little-endian uint64 at some
  // offset i, and its first entry, the first chunk, is i + 13 × 8.
  std::size_t first_chunk = 0;
  for (std::size_t i = 8; i + 8 <= good.size() && i < 4096; ++i) {
    std::uint64_t v;
    std::memcpy(&v, good.data() + i, 8);
    // 13 chunks of 16 rows → the table holds 13 values; the first equals i + 13 * 8.
    if (v == i + 13 * 8) {
      first_chunk = static_cast<std::size_t>(v);
      break;
    }
  }
  ASSERT_GT(first_chunk, 0u);
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<unsigned char> bad = good;
    std::uniform_int_distribution<std::size_t> where(first_chunk, bad.size() - 1);
    for (int k = 0; k < 1 + trial % 4; ++k) bad[where(rng)] ^= static_cast<unsigned char>(1 + rng() % 255);
    const std::string g = dir + "/bad" + std::to_string(trial) + ".exr";
    spit(g, bad);
    expect_data_error(g);
  }
}

}  // namespace
}  // namespace probe
