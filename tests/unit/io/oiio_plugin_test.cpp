#include "probe/io/oiio_plugin.h"

#include "probe/core/error.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <vector>

namespace probe {
namespace {

namespace fs = std::filesystem;

// Each test in its own directory, named after the test (test_dir.h).
class OiioPlugin : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = probe::testing::test_dir(); }
  std::string path(const std::string& file) const { return (fs::path(dir_) / file).string(); }

  std::string dir_;
};

// A minimal little-endian baseline TIFF of float32 samples, the IFD before the pixels (so a
// truncated file still opens and fails while decoding). channels 1 (grey), 3 (RGB) or 4 (RGBA);
// tile > 0 writes tile × tile tiles (edge tiles padded), else one strip.
void write_float_tiff(const std::string& path, int w, int h, int channels,
                      const std::vector<float>& samples, int tile = 0) {
  struct Tag {
    std::uint16_t id, type;  // type 3 = SHORT, 4 = LONG
    std::vector<std::uint32_t> values;
  };
  const auto n = static_cast<std::uint32_t>(channels);
  // The pixel blocks (one strip, or the tiles in row-major order), as float32 samples.
  std::vector<std::vector<float>> blocks;
  const int bw = tile > 0 ? tile : w, bh = tile > 0 ? tile : h;
  for (int by = 0; by < h; by += bh)
    for (int bx = 0; bx < w; bx += bw) {
      std::vector<float> block(static_cast<std::size_t>(bw) * bh * n, 0.0f);
      for (int y = by; y < std::min(h, by + bh); ++y)
        for (int x = bx; x < std::min(w, bx + bw); ++x)
          for (std::uint32_t c = 0; c < n; ++c)
            block[((y - by) * bw + (x - bx)) * n + c] = samples[(y * w + x) * n + c];
      blocks.push_back(std::move(block));
    }
  std::vector<std::uint32_t> offsets, counts;
  std::vector<Tag> tags = {{256, 4, {std::uint32_t(w)}},
                           {257, 4, {std::uint32_t(h)}},
                           {258, 3, std::vector<std::uint32_t>(n, 32)},
                           {259, 3, {1}},                // no compression
                           {262, 3, {n == 1 ? 1u : 2u}}, // BlackIsZero / RGB
                           {277, 3, {n}},
                           {284, 3, {1}}};               // contiguous
  if (tile > 0) {
    tags.push_back({322, 4, {std::uint32_t(tile)}});
    tags.push_back({323, 4, {std::uint32_t(tile)}});
  } else {
    tags.push_back({278, 4, {std::uint32_t(h)}});
  }
  const std::uint16_t offsets_id = tile > 0 ? 324 : 273, counts_id = tile > 0 ? 325 : 279;
  tags.push_back({offsets_id, 4, std::vector<std::uint32_t>(blocks.size())});
  tags.push_back({counts_id, 4, std::vector<std::uint32_t>(blocks.size())});
  if (n == 4) tags.push_back({338, 3, {2}});  // ExtraSamples: unassociated alpha
  tags.push_back({339, 3, std::vector<std::uint32_t>(n, 3)});  // SampleFormat: IEEE float
  std::sort(tags.begin(), tags.end(), [](const Tag& a, const Tag& b) { return a.id < b.id; });

  // Layout: header, IFD, out-of-line tag values, pixel blocks.
  auto bytes_of = [](const Tag& t) { return t.values.size() * (t.type == 3 ? 2 : 4); };
  std::uint32_t next = 8 + 2 + 12 * static_cast<std::uint32_t>(tags.size()) + 4;
  for (const Tag& t : tags)
    if (bytes_of(t) > 4) next += static_cast<std::uint32_t>(bytes_of(t));
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const auto size = static_cast<std::uint32_t>(blocks[i].size() * 4);
    for (Tag& t : tags) {
      if (t.id == offsets_id) t.values[i] = next;
      if (t.id == counts_id) t.values[i] = size;
    }
    next += size;
  }
  std::vector<std::uint8_t> out = {'I', 'I', 42, 0};
  auto put = [&](std::uint32_t v, int size) {
    for (int i = 0; i < size; ++i) out.push_back((v >> (8 * i)) & 0xff);
  };
  put(8, 4);
  put(static_cast<std::uint32_t>(tags.size()), 2);
  std::uint32_t extra = 8 + 2 + 12 * static_cast<std::uint32_t>(tags.size()) + 4;
  for (const Tag& t : tags) {
    put(t.id, 2);
    put(t.type, 2);
    put(static_cast<std::uint32_t>(t.values.size()), 4);
    if (bytes_of(t) > 4) {
      put(extra, 4);
      extra += static_cast<std::uint32_t>(bytes_of(t));
      continue;
    }
    for (auto v : t.values) put(v, t.type == 3 ? 2 : 4);
    for (std::size_t b = bytes_of(t); b < 4; ++b) out.push_back(0);
  }
  put(0, 4);  // no next IFD
  for (const Tag& t : tags)
    if (bytes_of(t) > 4)
      for (auto v : t.values) put(v, t.type == 3 ? 2 : 4);
  for (const auto& block : blocks) {
    const std::size_t at = out.size();
    out.resize(at + block.size() * 4);
    std::memcpy(out.data() + at, block.data(), block.size() * 4);
  }
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(out.data()),
                                              static_cast<std::streamsize>(out.size()));
}

Image gradient(int w, int h) {
  Image img(w, h);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at(c, x, y) = (c + 1) * 1000.0f * x + 0.1f * y + 1e-4f * c + 3.0e-7f * (x * y);
  return img;
}

int exit_code_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.exit_code();
  }
  return 0;
}

TEST_F(OiioPlugin, FloatTiffRoundTripIsExact) {
  Image img = gradient(37, 150);  // not a multiple of the 64-row strips
  img.meta.layout = "latlong";
  img.meta.orientation_deg = 12.5;
  img.meta.nits_per_unit = 179.0;
  const std::string file = path("probe.tif");
  format_plugin().write(file, img, WriteOptions{});
  const auto src = format_plugin().open(file, -1);
  ASSERT_EQ(src->width(), 37);
  ASSERT_EQ(src->height(), 150);
  const Image back = read_all(*src);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
      ASSERT_EQ(back.plane(c)[i], img.plane(c)[i]) << "channel " << c << " pixel " << i;
  EXPECT_EQ(back.meta.format, "tiff");
  EXPECT_EQ(back.meta.pixel_type, "float");  // WriteOptions.half is for EXR only
  EXPECT_EQ(back.meta.source_channels, 3);
  EXPECT_FALSE(back.meta.alpha_ignored);
  // TIFF drops unknown attributes; the plugin carries them as JSON in ImageDescription.
  EXPECT_EQ(back.meta.layout, "latlong");
  EXPECT_EQ(back.meta.orientation_deg, 12.5);
  EXPECT_EQ(back.meta.nits_per_unit, 179.0);
}

TEST_F(OiioPlugin, EightBitPngRoundTrip) {
  const int w = 5, h = 3;
  std::vector<std::uint8_t> rgb(w * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 17 % 256);
  const std::string file = path("preview.png");
  format_plugin().write_8bit(file, w, h, rgb.data());
  const auto src = format_plugin().open(file, -1);
  const Image back = read_all(*src);
  EXPECT_EQ(back.meta.format, "png");
  EXPECT_EQ(back.meta.pixel_type, "uint8");
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        // Why compare codes: OIIO normalises v as v · (1/255), one float ulp from v / 255.
        ASSERT_EQ(std::lround(back.at(c, x, y) * 255.0f), rgb[(y * w + x) * 3 + c]);
}

TEST_F(OiioPlugin, FourChannelTiffIgnoresAlpha) {
  const std::vector<float> rgba = {1, 2, 3, 0.5f, 4, 5, 6, 0.25f};  // 2 × 1 pixels
  const std::string file = path("rgba.tif");
  write_float_tiff(file, 2, 1, 4, rgba);
  const auto src = format_plugin().open(file, -1);
  const Image back = read_all(*src);
  EXPECT_TRUE(back.meta.alpha_ignored);
  EXPECT_EQ(back.meta.source_channels, 4);
  EXPECT_EQ(back.at(0, 1, 0), 4.0f);
  EXPECT_EQ(back.at(1, 1, 0), 5.0f);
  EXPECT_EQ(back.at(2, 1, 0), 6.0f);
  EXPECT_EQ(back.at(2, 0, 0), 3.0f);
}

TEST_F(OiioPlugin, OneChannelTiffGivesGrey) {
  const std::vector<float> grey = {0.5f, 2.0f, 1e4f};
  const std::string file = path("grey.tif");
  write_float_tiff(file, 3, 1, 1, grey);
  const auto src = format_plugin().open(file, -1);
  const Image back = read_all(*src);
  EXPECT_EQ(back.meta.source_channels, 1);
  EXPECT_FALSE(back.meta.alpha_ignored);
  for (int x = 0; x < 3; ++x)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back.at(c, x, 0), grey[x]);
}

TEST_F(OiioPlugin, TiledTiffReadsInStrips) {
  const int w = 21, h = 40, tile = 16;  // partial tiles at the right and bottom edges
  std::vector<float> rgb(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = 0.5f * static_cast<float>(i);
  const std::string file = path("tiled.tif");
  write_float_tiff(file, w, h, 3, rgb, tile);
  const auto src = format_plugin().open(file, -1);
  EXPECT_EQ(src->preferred_strip(), tile);
  Image back(w, h);
  for (int y = 0; y < h;) {  // odd strips that straddle tile rows
    const int n = std::min(7, h - y);
    const std::size_t at = static_cast<std::size_t>(y) * w;
    src->read_rows(n, back.plane(0) + at, back.plane(1) + at, back.plane(2) + at);
    y += n;
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(back.at(c, x, y), rgb[(static_cast<std::size_t>(y) * w + x) * 3 + c])
            << x << "," << y << " channel " << c;
}

TEST_F(OiioPlugin, MissingFileIsNoInput) {
  EXPECT_EQ(exit_code_of([&] { format_plugin().open(path("absent.tif"), -1); }), kExitNoInput);
}

TEST_F(OiioPlugin, TextFileNamedTifIsBadData) {
  const std::string file = path("x.tif");
  std::ofstream(file) << "this is not an image\n";
  EXPECT_EQ(exit_code_of([&] { format_plugin().open(file, -1); }), kExitData);
}

TEST_F(OiioPlugin, TruncatedTiffIsBadDataNotACrash) {
  std::vector<float> samples(64 * 64 * 3, 1.0f);
  const std::string file = path("cut.tif");
  write_float_tiff(file, 64, 64, 3, samples);
  fs::resize_file(file, fs::file_size(file) / 2);  // header intact, half the pixels gone
  EXPECT_EQ(exit_code_of([&] {
              const auto src = format_plugin().open(file, -1);
              read_all(*src);
            }),
            kExitData);
  // The same through OIIO's own writer (zip-compressed strips).
  const std::string oiio_file = path("cut-oiio.tif");
  format_plugin().write(oiio_file, gradient(64, 64), WriteOptions{});
  fs::resize_file(oiio_file, fs::file_size(oiio_file) / 2);
  EXPECT_EQ(exit_code_of([&] {
              const auto src = format_plugin().open(oiio_file, -1);
              read_all(*src);
            }),
            kExitData);
}

TEST_F(OiioPlugin, MissingSubimageIsUsageError) {
  const std::string file = path("one.tif");
  format_plugin().write(file, gradient(4, 4), WriteOptions{});
  EXPECT_EQ(exit_code_of([&] { format_plugin().open(file, 1); }), kExitUsage);
}

TEST_F(OiioPlugin, RefusesFormatsWithoutFloatsAndUnknownExtensions) {
  const Image img = gradient(4, 4);
  EXPECT_EQ(exit_code_of([&] { format_plugin().write(path("a.bmp"), img, WriteOptions{}); }),
            kExitUsage);
  EXPECT_EQ(exit_code_of([&] { format_plugin().write(path("a.nosuch"), img, WriteOptions{}); }),
            kExitUsage);
}

TEST_F(OiioPlugin, UncreatableOutputIsCantCreate) {
  EXPECT_EQ(exit_code_of([&] {
              format_plugin().write(path("no-such-dir/a.tif"), gradient(4, 4), WriteOptions{});
            }),
            kExitCantCreate);
}

}  // namespace
}  // namespace probe
