#include "probe/io/rgbe.h"

#include "io/rgbe_internal.h"

#include "probe/core/error.h"

#include "shared_probe.h"
#include "test_dir.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace probe {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// Each test gets a directory of its own (safe under ctest -j).
class Rgbe : public probe::testing::TempDirTest {};

Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }

void append(Bytes& b, const Bytes& more) { b.insert(b.end(), more.begin(), more.end()); }

Bytes read_file_bytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

Bytes header(const std::string& resolution, const std::string& extra_lines = "") {
  return text("#?RADIANCE\n" + extra_lines + "FORMAT=32-bit_rle_rgbe\n\n" + resolution + "\n");
}

// Radiance's decoding of one RGBE pixel channel: (m + ½)·2^(e−136).
float radiance_value(int m, int e) {
  return e == 0 ? 0.0f : static_cast<float>(std::ldexp(m + 0.5, e - 136));
}

// Values spread log-uniformly over 1e-30 … 1e30, the channels of a pixel within 1e-3 … 1 of
// each other (wider spreads only quantise the small channels to 0.5 of a step).
Image random_image(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> exponent(-30.0, 30.0);
  std::uniform_real_distribution<double> ratio(1e-3, 1.0);
  Image img(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double base = std::pow(10.0, exponent(rng));
      for (int c = 0; c < 3; ++c) img.at(c, x, y) = static_cast<float>(base * ratio(rng));
    }
  }
  return img;
}

void expect_within_rgbe_quantum(const Image& in, const Image& out) {
  ASSERT_EQ(out.width(), in.width());
  ASSERT_EQ(out.height(), in.height());
  for (int y = 0; y < in.height(); ++y) {
    for (int x = 0; x < in.width(); ++x) {
      const float mx = std::max({in.at(0, x, y), in.at(1, x, y), in.at(2, x, y)});
      for (int c = 0; c < 3; ++c) {
        // Why: a shared exponent leaves 8 bits of mantissa for the largest channel; truncation
        // plus Radiance's +½ on decoding is off by at most half a step, 2^-9 of the exponent's
        // power of two, which is ≤ 2^-8 × the largest channel. 1e-6 covers float rounding.
        ASSERT_NEAR(out.at(c, x, y), in.at(c, x, y), mx * (std::ldexp(1.0, -8) + 1e-6))
            << "x " << x << " y " << y << " channel " << c;
      }
    }
  }
}

Image read_rgbe(const std::string& p) {
  auto src = open_rgbe(p);
  return read_all(*src);
}

void expect_data_error(const std::string& p, const std::string& needle) {
  try {
    read_rgbe(p);
    ADD_FAILURE() << "no DataError for " << p;
  } catch (const DataError& e) {
    EXPECT_EQ(e.exit_code(), kExitData);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST_F(Rgbe, RoundTripsWithinTheQuantumAtEveryWidth) {
  // 1 and 7: flat (< 8); 8, 300: RLE; 32769: flat again (> 32767, as Radiance writes).
  for (int width : {1, 7, 8, 300, 32769}) {
    SCOPED_TRACE("width " + std::to_string(width));
    const Image img = random_image(width, 3, static_cast<unsigned>(width));
    const std::string p = path("w" + std::to_string(width) + ".hdr");
    write_rgbe(p, img);
    const Image back = read_rgbe(p);
    expect_within_rgbe_quantum(img, back);
    EXPECT_EQ(back.meta.compression, width >= 8 && width <= 32767 ? "rle" : "flat");
    EXPECT_EQ(back.meta.format, "rgbe");
    EXPECT_EQ(back.meta.pixel_type, "rgbe");
  }
}

// Large strips are converted on a second thread; the result must not depend on it, and a
// corrupt row must surface as DataError from that path too.
TEST_F(Rgbe, TwoThreadDecodingMatchesOneThread) {
  const int w = 8192, h = 600;  // 32 KiB of scanline a row: a 600-row read takes two rounds
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img.at(c, x, y) = float((x % 97 == c ? 1e4 : 1.0) * (1 + (x * 7 + y * 13) % 251) * 1e-3);
  const std::string p = path("big.hdr");
  write_rgbe(p, img);
  const auto decode = [&](int threads, int strip) {
    set_rgbe_threads(threads);
    auto src = open_rgbe(p);
    Image out(w, h);
    for (int y = 0; y < h; y += strip) {
      const int n = std::min(strip, h - y);
      const std::size_t at = std::size_t(y) * w;
      src->read_rows(n, out.plane(0) + at, out.plane(1) + at, out.plane(2) + at);
    }
    set_rgbe_threads(0);
    return out;
  };
  const Image one = decode(1, 64);
  expect_within_rgbe_quantum(img, one);
  for (int strip : {64, 600}) {
    const Image two = decode(2, strip);
    EXPECT_TRUE(std::equal(one.plane(0), one.plane(0) + 3 * one.pixel_count(), two.plane(0)))
        << "strip " << strip;
  }
  Bytes bytes = read_file_bytes(p);
  bytes.resize(bytes.size() - 1000);
  const std::string cut = write_bytes("cut.hdr", bytes);
  set_rgbe_threads(2);
  expect_data_error(cut, "row 599");
  set_rgbe_threads(0);
}

TEST_F(Rgbe, WriterUsesRunsForFlatAreas) {
  Image img(300, 4);
  std::fill(img.plane(0), img.plane(0) + img.pixel_count(), 1.0f);
  const std::string p = path("flat.hdr");
  write_rgbe(p, img);
  // 4 channel records of 3 runs (127 + 127 + 46) at 2 bytes each, plus the 4-byte marker:
  // 28 bytes a row against 1200 flat.
  constexpr std::uintmax_t kHeaderAtMost = 100;  // magic, SOFTWARE, FORMAT, resolution lines
  EXPECT_LT(fs::file_size(p), kHeaderAtMost + 4 * 28);
  const Image back = read_rgbe(p);
  EXPECT_EQ(back.at(0, 299, 3), radiance_value(128, 129));
  EXPECT_EQ(back.at(1, 0, 0), radiance_value(0, 129));
}

TEST_F(Rgbe, NegativeNanAndTinyPixelsBecomeZero) {
  Image img(8, 1);
  for (int c = 0; c < 3; ++c) {
    img.at(c, 0, 0) = -1.0f;
    img.at(c, 1, 0) = std::nanf("");
    img.at(c, 2, 0) = 1e-33f;  // Radiance's setcolr: a pixel at most 1e-32 is black
    img.at(c, 3, 0) = 0.0f;
    img.at(c, 4, 0) = INFINITY;
  }
  const std::string p = path("special.hdr");
  write_rgbe(p, img);
  const Image back = read_rgbe(p);
  for (int x = 0; x < 4; ++x)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back.at(c, x, 0), 0.0f) << "x " << x;
  // Inf is clamped to the largest RGBE value, mantissa 255 with exponent byte 255.
  EXPECT_EQ(back.at(0, 4, 0), radiance_value(255, 255));
}

TEST_F(Rgbe, ParsesAHandBuiltFlatFile) {
  Bytes b = header("-Y 2 +X 3");
  append(b, {128, 64, 0, 129, 0, 0, 0, 0, 200, 100, 50, 136,   // row 0
             255, 255, 255, 255, 1, 2, 3, 10, 128, 128, 128, 1});  // row 1
  const Image img = read_rgbe(write_bytes("flat.hdr", b));
  ASSERT_EQ(img.width(), 3);
  ASSERT_EQ(img.height(), 2);
  EXPECT_EQ(img.meta.compression, "flat");
  EXPECT_EQ(img.at(0, 0, 0), 128.5f / 128.0f);  // (m + ½)·2^(129−136)
  EXPECT_EQ(img.at(1, 0, 0), 64.5f / 128.0f);
  EXPECT_EQ(img.at(2, 0, 0), 0.5f / 128.0f);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(img.at(c, 1, 0), 0.0f);  // e = 0 is exactly 0
  EXPECT_EQ(img.at(0, 2, 0), 200.5f);
  EXPECT_EQ(img.at(2, 2, 0), 50.5f);
  EXPECT_EQ(img.at(0, 0, 1), radiance_value(255, 255));
  EXPECT_EQ(img.at(2, 1, 1), radiance_value(3, 10));    // subnormal-range scale, still exact
  EXPECT_EQ(img.at(1, 2, 1), radiance_value(128, 1));
}

TEST_F(Rgbe, ParsesOldStyleRunsIncludingMultiByteCounts) {
  Bytes b = header("-Y 2 +X 300");
  // Row 0: A, then repeat counts 2 and 1 (= 2 + 1·256 = 258 copies), then 41 literal B.
  append(b, {150, 100, 50, 130, 1, 1, 1, 2, 1, 1, 1, 1});
  for (int i = 0; i < 41; ++i) append(b, {10, 20, 30, 128});
  // Row 1: A, repeat 9, B, repeat 289.
  append(b, {150, 100, 50, 130, 1, 1, 1, 9, 10, 20, 30, 128, 1, 1, 1, 33, 1, 1, 1, 1});
  const Image img = read_rgbe(write_bytes("old.hdr", b));
  EXPECT_EQ(img.meta.compression, "rle");
  EXPECT_EQ(img.at(0, 0, 0), radiance_value(150, 130));
  EXPECT_EQ(img.at(2, 258, 0), radiance_value(50, 130));
  EXPECT_EQ(img.at(1, 259, 0), radiance_value(20, 128));
  EXPECT_EQ(img.at(1, 299, 0), radiance_value(20, 128));
  EXPECT_EQ(img.at(0, 9, 1), radiance_value(150, 130));
  EXPECT_EQ(img.at(0, 10, 1), radiance_value(10, 128));
  EXPECT_EQ(img.at(2, 299, 1), radiance_value(30, 128));
}

TEST_F(Rgbe, MixesScanlineStylesWithinOneFile) {
  Bytes b = header("-Y 3 +X 10");
  append(b, {2, 2, 0, 10, 138, 40, 138, 80, 5, 1, 2, 3, 4, 5, 133, 9, 138, 131});  // new style
  for (int x = 0; x < 10; ++x) append(b, {std::uint8_t(x + 128), 0, 0, 130});      // flat
  append(b, {7, 7, 7, 132, 1, 1, 1, 9});                                           // old style
  const Image img = read_rgbe(write_bytes("mixed.hdr", b));
  EXPECT_EQ(img.meta.compression, "rle");
  EXPECT_EQ(img.at(0, 9, 0), radiance_value(40, 131));
  EXPECT_EQ(img.at(1, 3, 0), radiance_value(80, 131));
  EXPECT_EQ(img.at(2, 4, 0), radiance_value(5, 131));
  EXPECT_EQ(img.at(2, 5, 0), radiance_value(9, 131));
  EXPECT_EQ(img.at(0, 9, 1), radiance_value(137, 130));
  EXPECT_EQ(img.at(1, 9, 2), radiance_value(7, 132));
}

TEST_F(Rgbe, ReportsExposureProductPrimariesAndCaptureMetadata) {
  Bytes b = text(
      "#?RGBE\n"
      "# a comment\n"
      "\tpfilt -x /2 -y /2\n"
      "EXPOSURE=2\n"
      "EXPOSURE= 1.5\n"
      "PRIMARIES= 0.708 0.292 0.170 0.797 0.131 0.046 0.3127 0.3290\n"
      "COLORCORR= 1 1.1 0.9\n"
      "CAPDATE= 2021:06:21 12:30:00\n"
      "GMT= 2021:06:21 10:30:00\n"
      "LATLONG= 47.5 10.3\n"
      "PROBE_CAMERA=test rig\n"
      "SOFTWARE=something\n"
      "FORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n");
  append(b, {128, 128, 128, 129});
  const Image img = read_rgbe(write_bytes("meta.hdr", b));
  ASSERT_TRUE(img.meta.radiance_exposure);
  EXPECT_DOUBLE_EQ(*img.meta.radiance_exposure, 3.0);
  EXPECT_EQ(img.at(0, 0, 0), 128.5f / 128.0f);  // EXPOSURE is reported, not applied
  ASSERT_TRUE(img.meta.chromaticities);
  EXPECT_EQ(img.meta.chromaticities->green[1], 0.797);
  EXPECT_EQ(img.meta.chromaticities->white[0], 0.3127);
  EXPECT_EQ(img.meta.extra.at("CAPDATE"), "2021:06:21 12:30:00");
  EXPECT_EQ(img.meta.extra.at("GMT"), "2021:06:21 10:30:00");
  EXPECT_EQ(img.meta.extra.at("LATLONG"), "47.5 10.3");
  EXPECT_EQ(img.meta.extra.at("COLORCORR"), "1 1.1 0.9");
  EXPECT_EQ(img.meta.extra.at("PROBE_CAMERA"), "test rig");
  EXPECT_EQ(img.meta.extra.count("SOFTWARE"), 0u);
}

TEST_F(Rgbe, IgnoresPhotoshopsAllZeroPrimaries) {
  // Regression: Photoshop writes PRIMARIES=0 0 0 0 0 0 0 0 (e.g. rooitou_park_1k.hdr).
  Bytes b = header("-Y 1 +X 1", "PRIMARIES=0 0 0 0 0 0 0 0\nGAMMA=1\n");
  append(b, {128, 128, 128, 129});
  const Image img = read_rgbe(write_bytes("ps.hdr", b));
  EXPECT_FALSE(img.meta.chromaticities);
  EXPECT_FALSE(img.meta.radiance_exposure);
}

TEST_F(Rgbe, ProbeMetadataRoundTrips) {
  Image img = random_image(16, 2, 7);
  img.meta.layout = "latlong";
  img.meta.orientation_deg = 12.5;
  img.meta.nits_per_unit = 179.0 / 3;
  img.meta.colorspace = "lin_rec709";
  img.meta.lights_json = R"({"format":"probe-lights/1","lights":[]})";
  img.meta.radiance_exposure = 0.25;
  Chromaticities c;
  c.red = {0.7347, 0.2653};
  img.meta.chromaticities = c;
  img.meta.extra["CAPDATE"] = "2020:01:02 03:04:05";
  img.meta.extra["LATLONG"] = "-33.9 18.4";
  img.meta.extra["COLORCORR"] = "1 1.1 0.9";
  img.meta.extra["probe:note"] = "kept";
  img.meta.extra["capDate"] = "not a Radiance key";
  const std::string p = path("probe.hdr");
  write_rgbe(p, img);
  const Image back = read_rgbe(p);
  EXPECT_EQ(back.meta.layout, img.meta.layout);
  EXPECT_EQ(back.meta.orientation_deg, img.meta.orientation_deg);
  EXPECT_EQ(back.meta.nits_per_unit, img.meta.nits_per_unit);  // shortest exact decimal text
  EXPECT_EQ(back.meta.colorspace, img.meta.colorspace);
  EXPECT_EQ(back.meta.lights_json, img.meta.lights_json);
  EXPECT_EQ(back.meta.radiance_exposure, img.meta.radiance_exposure);
  EXPECT_EQ(back.meta.chromaticities, img.meta.chromaticities);
  EXPECT_EQ(back.meta.extra.at("CAPDATE"), "2020:01:02 03:04:05");
  EXPECT_EQ(back.meta.extra.at("LATLONG"), "-33.9 18.4");
  EXPECT_EQ(back.meta.extra.at("COLORCORR"), "1 1.1 0.9");
  EXPECT_EQ(back.meta.extra.at("probe:note"), "kept");
  EXPECT_EQ(back.meta.extra.count("capDate"), 0u);
  const Bytes bytes = read_file_bytes(p);
  const std::string head(bytes.begin(), bytes.begin() + 11);
  EXPECT_EQ(head, "#?RADIANCE\n");
}

TEST_F(Rgbe, DeliversBottomUpPicturesTopDown) {
  Bytes b = header("+Y 3 +X 2");
  append(b, {200, 0, 0, 129, 201, 0, 0, 129});   // file scanline 0 = bottom row (y = 2)
  append(b, {150, 0, 0, 129, 151, 0, 0, 129});   // y = 1
  append(b, {128, 0, 0, 129, 129, 0, 0, 129});   // top row (y = 0)
  auto src = open_rgbe(write_bytes("up.hdr", b));
  ASSERT_EQ(src->height(), 3);
  std::vector<float> r(2), g(2), bl(2);
  const float expect[3][2] = {{128, 129}, {150, 151}, {200, 201}};
  for (int y = 0; y < 3; ++y) {
    src->read_rows(1, r.data(), g.data(), bl.data());
    EXPECT_EQ(r[0], (expect[y][0] + 0.5f) / 128.0f) << "row " << y;
    EXPECT_EQ(r[1], (expect[y][1] + 0.5f) / 128.0f) << "row " << y;
  }
}

// Peak resident memory of this process so far, in MiB (each test runs in a process of its own).
double peak_rss_mib() {
  struct rusage u {};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // KiB on Linux
}

TEST_F(Rgbe, BottomUpHeadersDoNotAllocateTheirClaim) {
  // Regression: a +Y header claiming 2^28 pixels made open_rgbe allocate and clear 1 GiB
  // before it found the file truncated.
  Bytes b = header("+Y 16384 +X 16384");
  append(b, {2, 2, 0x40, 0x00});  // a new-style scanline that ends at once
  const std::string p = write_bytes("claim.hdr", b);
  const double before = peak_rss_mib();
  expect_data_error(p, "truncated");
  // 256 MiB: a quarter of the claim, far above the reader's own buffers (a few MiB).
  EXPECT_LT(peak_rss_mib() - before, 256.0);
}

TEST_F(Rgbe, DeliversWideRunLengthBottomUpPicturesTopDown) {
  // Kept as stored and decoded again when read: new-style and old-style runs, and a flat row.
  const int w = 300;
  Bytes b = header("+Y 3 +X 300");
  append(b, {2, 2, 1, 44});  // bottom row (y = 2): new style, every pixel (200, 0, 0, 129)
  for (int c = 0; c < 4; ++c) {
    const std::uint8_t v = c == 0 ? 200 : c == 3 ? 129 : 0;
    append(b, {128 + 127, v, 128 + 127, v, 128 + 46, v});
  }
  append(b, {150, 0, 0, 129, 1, 1, 1, 43, 1, 1, 1, 1});  // y = 1: old style, 1 + 43 + 256 pixels
  for (int x = 0; x < w; ++x) append(b, {128, 0, 0, 129});  // top row: flat
  auto src = open_rgbe(write_bytes("wide.hdr", b));
  std::vector<float> r(3 * w), g(3 * w), bl(3 * w);
  src->read_rows(3, r.data(), g.data(), bl.data());
  const float expect[3] = {128.5f / 128.0f, 150.5f / 128.0f, 200.5f / 128.0f};
  for (int y = 0; y < 3; ++y)
    for (int x : {0, 1, 43, 44, 299}) EXPECT_EQ(r[std::size_t(y) * w + x], expect[y]) << x << ", " << y;
}

TEST_F(Rgbe, RefusesOtherOrientationsByName) {
  Bytes b = header("-Y 1 -X 1");
  append(b, {128, 128, 128, 129});
  expect_data_error(write_bytes("mx.hdr", b), "-Y 1 -X 1");
  Bytes t = header("+X 1 -Y 1");
  append(t, {128, 128, 128, 129});
  expect_data_error(write_bytes("tr.hdr", t), "+X 1 -Y 1");
}

TEST_F(Rgbe, RefusesBadHeaders) {
  expect_data_error(write_bytes("empty.hdr", {}), "empty");
  expect_data_error(write_bytes("magic.hdr", text("#?RAYSHADE\n\n-Y 1 +X 1\n")),
                    "not a Radiance picture");
  expect_data_error(write_bytes("xyze.hdr", text("#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n")),
                    "XYZE");
  expect_data_error(write_bytes("noend.hdr", text("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n")),
                    "truncated Radiance header");
  expect_data_error(write_bytes("exp.hdr", text("#?RADIANCE\nEXPOSURE=-2\n\n-Y 1 +X 1\n")),
                    "EXPOSURE");
  expect_data_error(write_bytes("zero.hdr", header("-Y 0 +X 5")), "height 0");
  expect_data_error(write_bytes("huge.hdr", header("-Y 5 +X 2000000")), "width 2000000");
  expect_data_error(write_bytes("big.hdr", header("-Y 1048576 +X 1048576")), "too large");
  expect_data_error(write_bytes("junk.hdr", header("-Y 5 +X 5x")), "bad width");
  expect_data_error(write_bytes("nores.hdr", header("")), "bad resolution line");
}

TEST_F(Rgbe, RefusesCorruptPixelData) {
  Image img = random_image(300, 10, 3);
  const std::string good = path("good.hdr");
  write_rgbe(good, img);
  const Bytes bytes = read_file_bytes(good);
  // Truncated at half: the row where the data ends is named (rows are ~1.2 kB, so row 4 or 5).
  const std::string half =
      write_bytes("half.hdr", Bytes(bytes.begin(), bytes.begin() + bytes.size() / 2));
  expect_data_error(half, "the file ends inside it");
  expect_data_error(half, "row ");
  // A run of 127 in a 10-pixel scanline.
  Bytes run = header("-Y 1 +X 10");
  append(run, {2, 2, 0, 10, 128 + 127, 5});
  expect_data_error(write_bytes("run.hdr", run), "row 0: a run overflows");
  Bytes lit = header("-Y 2 +X 10");
  append(lit, {2, 2, 0, 10, 138, 1, 138, 1, 138, 1, 138, 129});
  append(lit, {2, 2, 0, 10, 11, 1});
  expect_data_error(write_bytes("lit.hdr", lit), "row 1: a literal span overflows");
  Bytes len = header("-Y 1 +X 10");
  append(len, {2, 2, 0, 11});
  expect_data_error(write_bytes("len.hdr", len), "length does not match");
  Bytes rep = header("-Y 1 +X 4");
  append(rep, {128, 0, 0, 129, 1, 1, 1, 4});
  expect_data_error(write_bytes("rep.hdr", rep), "repeat run overflows");
  Bytes garbage = text("#?RADIANCE\n\n-Y 4 +X 4\n");
  for (int i = 0; i < 7; ++i) append(garbage, {0xde, 0xad, 0xbe, 0xef});
  expect_data_error(write_bytes("garbage.hdr", garbage), "row 1");
}

// Every prefix and many random corruptions of a valid file either read or give DataError.
TEST_F(Rgbe, SurvivesTruncationAndFuzzing) {
  Image img = random_image(40, 6, 11);
  for (int x = 10; x < 30; ++x) img.at(0, x, 2) = img.at(1, x, 2) = img.at(2, x, 2) = 3.0f;
  const std::string good = path("good.hdr");
  write_rgbe(good, img);
  const Bytes bytes = read_file_bytes(good);
  const std::string p = path("fuzz.hdr");
  int errors = 0;
  for (std::size_t n = 0; n < bytes.size(); n += 5) {
    write_bytes("fuzz.hdr", Bytes(bytes.begin(), bytes.begin() + n));
    try {
      read_rgbe(p);
    } catch (const DataError&) {
      ++errors;
    }
  }
  EXPECT_EQ(errors, int((bytes.size() + 4) / 5));  // every strict prefix is incomplete
  std::mt19937 rng(5);
  for (int iter = 0; iter < 500; ++iter) {
    Bytes b = bytes;
    const int flips = 1 + int(rng() % 8);
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    write_bytes("fuzz.hdr", b);
    try {
      read_rgbe(p);
    } catch (const DataError&) {
    }
  }
}

TEST_F(Rgbe, MissingFileIsNoInput) {
  try {
    open_rgbe(path("absent.hdr"));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitNoInput);
    EXPECT_NE(std::string(e.what()).find("absent.hdr"), std::string::npos);
  }
}

TEST_F(Rgbe, UncreatableOutputIsCantCreate) {
  try {
    write_rgbe(path("no/such/dir/x.hdr"), Image(2, 2));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitCantCreate);
  }
}

TEST_F(Rgbe, SniffsTheMagic) {
  const auto sniff = [](const std::string& s) {
    return looks_like_rgbe(reinterpret_cast<const unsigned char*>(s.data()), s.size());
  };
  EXPECT_TRUE(sniff("#?RADIANCE\nFORMAT"));
  EXPECT_TRUE(sniff("#?RGBE\n"));
  EXPECT_FALSE(sniff("#?RADIANCEX\n"));
  EXPECT_FALSE(sniff("#?RADI"));
  EXPECT_FALSE(sniff("PF\n"));
}

TEST_F(Rgbe, ReadsTheRooitouParkProbe) {
  const std::string p = probe::testing::sample_probe();
  auto src = open_rgbe(p);
  ASSERT_EQ(src->width(), 1024);
  ASSERT_EQ(src->height(), 512);
  EXPECT_EQ(src->meta().compression, "rle");
  EXPECT_FALSE(src->meta().chromaticities);  // its PRIMARIES line is all zeros
  // Read in odd strips to exercise strip boundaries.
  std::vector<float> r(37 * 1024), g(r.size()), b(r.size());
  float peak = 0.0f;
  double lum_max = 0.0;
  while (src->next_row() < src->height()) {
    const int n = std::min(37, src->height() - src->next_row());
    src->read_rows(n, r.data(), g.data(), b.data());
    for (std::size_t i = 0; i < std::size_t(n) * 1024; ++i) {
      peak = std::max({peak, r[i], g[i], b[i]});
      lum_max = std::max(lum_max, 0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i]);
    }
  }
  // The sun's red channel is mantissa 135, exponent 145: Radiance reads (135 + ½)·2^9, where
  // OIIO's m·2^(e−136) gives 69120.
  EXPECT_EQ(peak, 69376.0f);
  // Why: MANIFEST's lum_max 64889.8 (Rec.709 weights) was measured through OIIO, whose decoding
  // is 0.2–0.4 % below Radiance's (½ of a mantissa of 128…255), so ours is up to 0.5 % above.
  EXPECT_GE(lum_max, 64889.8);
  EXPECT_LE(lum_max, 64889.8 * 1.005);
}

// Radiance's setcolr (src/common/color.c), as it is written there: frexp and double.
void radiance_setcolr(float r, float g, float b, std::uint8_t out[4]) {
  double d = std::max({r, g, b});
  if (d <= 1e-32) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  int e = 0;
  d = std::frexp(d, &e) * 256.0 / d;
  out[0] = static_cast<std::uint8_t>(r * d);
  out[1] = static_cast<std::uint8_t>(g * d);
  out[2] = static_cast<std::uint8_t>(b * d);
  out[3] = static_cast<std::uint8_t>(e + 128);
}

// The encoder reads the exponent from the float's bits and scales in float; it must give
// setcolr's bytes for every encodable pixel: random ones over the whole range, and the edges
// (powers of two and their neighbours, the 1e-32 floor, the largest encodable value).
TEST_F(Rgbe, FloatToRgbeIsRadiancesSetcolr) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-33.0, 38.2);
  std::uniform_real_distribution<double> ratio(0.0, 1.0);
  std::vector<float> maxima;
  for (int i = 0; i < 2000000; ++i) maxima.push_back(static_cast<float>(std::pow(10.0, exponent(rng))));
  for (int k = -106; k <= 126; ++k) {
    const float p = std::ldexp(1.0f, k);
    maxima.insert(maxima.end(), {p, std::nextafter(p, 0.0f), std::nextafter(p, INFINITY)});
  }
  const float floor32 = 1e-32f;
  maxima.insert(maxima.end(), {floor32, std::nextafter(floor32, 0.0f), std::nextafter(floor32, 1.0f),
                               rgbe_detail::kMaxEncodable});
  for (float mx : maxima) {
    if (mx > rgbe_detail::kMaxEncodable) continue;  // clamped first, then encoded: covered below
    const float r = mx, g = static_cast<float>(mx * ratio(rng)), b = static_cast<float>(mx * ratio(rng) * 1e-3);
    for (const auto& [x, y, z] : {std::tuple{r, g, b}, std::tuple{g, r, b}, std::tuple{b, g, r}}) {
      std::uint8_t ours[4], theirs[4];
      rgbe_detail::float_to_rgbe(x, y, z, ours);
      radiance_setcolr(x, y, z, theirs);
      ASSERT_TRUE(std::equal(ours, ours + 4, theirs)) << x << " " << y << " " << z;
    }
  }
}

Image textured_image(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(c, x, y) = float((x / 16 % 3 == c ? 50.0 : 1.0) * (1 + (x / 5 + y) % 7));
  return img;
}

// Large images are encoded on several threads: the bytes must not depend on it.
TEST_F(Rgbe, WholeWritesAreTheSameOnAnyThreadCount) {
  const Image img = textured_image(2048, 700);  // > 2^18 pixels (threaded), two rounds of rows
  set_rgbe_threads(1);
  write_rgbe(path("one.hdr"), img);
  set_rgbe_threads(2);
  write_rgbe(path("two.hdr"), img);
  set_rgbe_threads(0);
  EXPECT_EQ(read_file_bytes(path("one.hdr")), read_file_bytes(path("two.hdr")));
  expect_within_rgbe_quantum(img, read_rgbe(path("two.hdr")));
}

// A patched write copies every unchanged scanline as stored (here flat, which the whole writer
// would run-length encode) and encodes only the changed rows.
TEST_F(Rgbe, PatchedWritesCopyTheUnchangedScanlines) {
  const int w = 40, h = 4;
  Bytes b = header("-Y 4 +X 40");
  std::vector<Bytes> rows(h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) append(rows[y], {std::uint8_t(128 + x), std::uint8_t(y), 7, 130});
    append(b, rows[y]);
  }
  const std::string in = write_bytes("in.hdr", b);
  Image img = read_rgbe(in);
  for (int x = 0; x < w; ++x) img.at(0, x, 2) = 0.25f;  // row 2 changed
  std::string why;
  ASSERT_TRUE(write_rgbe_patched(path("out.hdr"), in, img, {2}, &why)) << why;
  const Bytes out = read_file_bytes(path("out.hdr"));
  write_rgbe(path("whole.hdr"), img);
  const Bytes whole = read_file_bytes(path("whole.hdr"));
  const Image back = read_rgbe(path("out.hdr"));
  const Image source = read_rgbe(in);
  for (int y : {0, 1, 3})
    for (int c = 0; c < 3; ++c)
      for (int x = 0; x < w; ++x) ASSERT_EQ(back.at(c, x, y), source.at(c, x, y)) << "row " << y;
  for (int x = 0; x < w; ++x) EXPECT_NEAR(back.at(0, x, 2), 0.25f, 0.25f / 256) << x;
  // The copied rows are the source's own bytes, in order, after the new header.
  auto find = [](const Bytes& hay, const Bytes& needle) {
    return std::search(hay.begin(), hay.end(), needle.begin(), needle.end()) - hay.begin();
  };
  const auto at0 = find(out, rows[0]);
  ASSERT_LT(static_cast<std::size_t>(at0), out.size());
  EXPECT_EQ(find(out, rows[1]), at0 + 4 * w);
  EXPECT_EQ(Bytes(out.begin(), out.begin() + at0), Bytes(whole.begin(), whole.begin() + at0));  // header
  EXPECT_EQ(Bytes(out.end() - 4 * w, out.end()), rows[3]);
  EXPECT_LT(out.size(), b.size());  // row 2 now run-length encoded
}

TEST_F(Rgbe, PatchedWritesDeclineWhatTheyCannotCopy) {
  const Image img = textured_image(64, 8);
  const std::string in = path("in.hdr");
  write_rgbe(in, img);
  std::string why;
  // Another size.
  EXPECT_FALSE(write_rgbe_patched(path("o1.hdr"), in, textured_image(64, 9), {0}, &why));
  EXPECT_EQ(why, "the input's size differs from the image's");
  EXPECT_FALSE(fs::exists(path("o1.hdr")));
  // Bottom-up scanlines.
  Bytes up = header("+Y 3 +X 2");
  append(up, {200, 0, 0, 129, 201, 0, 0, 129, 150, 0, 0, 129, 151, 0, 0, 129, 128, 0, 0, 129, 129, 0, 0, 129});
  const std::string up_file = write_bytes("up.hdr", up);
  EXPECT_FALSE(write_rgbe_patched(path("o2.hdr"), up_file, read_rgbe(up_file), {0}, &why));
  EXPECT_EQ(why, "the input's scanlines are stored bottom-up (+Y)");
  EXPECT_FALSE(fs::exists(path("o2.hdr")));
  // A source truncated since it was read: nothing is left behind.
  Bytes cut = read_file_bytes(in);
  cut.resize(cut.size() - 10);
  write_bytes("in.hdr", cut);
  EXPECT_FALSE(write_rgbe_patched(path("o3.hdr"), in, img, {0}, &why));
  EXPECT_NE(why.find("the input's row 7 no longer reads"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(path("o3.hdr")));
  // A source that is gone.
  fs::remove(in);
  EXPECT_FALSE(write_rgbe_patched(path("o4.hdr"), in, img, {0}, &why));
  EXPECT_NE(why.find("the input no longer reads"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(path("o4.hdr")));
}

// The patched writer finds scanline ends by walking the records; on any bytes, valid or not, it
// must agree with the decoder on the outcome and the length.
TEST_F(Rgbe, ScanlineExtentAgreesWithTheDecoder) {
  const int w = 64;
  const Image img = textured_image(w, 3);
  write_rgbe(path("s.hdr"), img);
  const Bytes file = read_file_bytes(path("s.hdr"));
  const Bytes marker = {2, 2, 0, std::uint8_t(w)};
  const auto first = std::search(file.begin(), file.end(), marker.begin(), marker.end()) - file.begin();
  const Bytes lines(file.begin() + first, file.end());
  std::mt19937 rng(3);
  std::vector<std::uint8_t> a(4 * w + rgbe_detail::kSlack), b(a.size());
  for (int trial = 0; trial < 20000; ++trial) {
    Bytes buf = lines;
    const int flips = trial % 4;  // 0: the valid scanlines
    for (int k = 0; k < flips; ++k) buf[rng() % buf.size()] = static_cast<std::uint8_t>(rng());
    buf.resize(rng() % (buf.size() + 1));
    const std::size_t n = buf.size();
    buf.resize(n + rgbe_detail::kSlack);
    const auto d = rgbe_detail::decode_scanline(buf.data(), n, w, a.data());
    const auto e = rgbe_detail::scanline_extent(buf.data(), n, w, b.data());
    ASSERT_EQ(static_cast<int>(d.status), static_cast<int>(e.status)) << "trial " << trial;
    if (d.status == rgbe_detail::ScanStatus::kOk) {
      ASSERT_EQ(d.used, e.used) << "trial " << trial;
    }
  }
}

}  // namespace
}  // namespace probe
