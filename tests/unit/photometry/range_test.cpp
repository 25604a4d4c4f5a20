#include "probe/photometry/range.h"

#include "probe/io/image_io.h"
#include "probe/core/math.h"
#include "shared_probe.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace probe {
namespace {

const std::array<double, 3> kGrey{0.25, 0.5, 0.25};  // sums to 1: luminance of (v,v,v) is v

RangeResult analyse(const Image& img, const Layout& layout, double k, int plateau = 4, bool half = false) {
  RangeAnalysis a(layout, kGrey, plateau, half);
  a.add_rows(0, img.height(), img.plane(0), img.plane(1), img.plane(2));
  return a.finish(k);
}

Image filled(int w, int h, float v) {
  Image img(w, h);
  for (int c = 0; c < 3; ++c) std::fill(img.plane(c), img.plane(c) + img.pixel_count(), v);
  return img;
}

void set(Image& img, int x, int y, float v) {
  for (int c = 0; c < 3; ++c) img.at(c, x, y) = v;
}

TEST(Range, HalfStep) {
  EXPECT_EQ(half_step(4096.0), 4.0);
  EXPECT_EQ(half_step(1.0), std::ldexp(1.0, -10));
  EXPECT_EQ(half_step(1.5), std::ldexp(1.0, -10));
  EXPECT_EQ(half_step(0.0), 0.0);
}

TEST(Range, UniformMapIsExact) {
  const Layout layout(LayoutKind::kLatLong, 256, 128);
  const RangeResult r = analyse(filled(256, 128, 3.0f), layout, 100.0);
  EXPECT_DOUBLE_EQ(r.whole.min, 300.0);
  EXPECT_DOUBLE_EQ(r.whole.max, 300.0);
  EXPECT_NEAR(r.whole.mean, 300.0, 1e-12 * 300);
  for (double p : r.whole.percentiles) EXPECT_DOUBLE_EQ(p, 300.0);
  EXPECT_DOUBLE_EQ(r.whole.dynamic_range_floor1, 1.0);
  EXPECT_NEAR(r.horizontal_illuminance_lux / (kPi * 300.0), 1.0, 1e-12);
  EXPECT_NEAR(r.downward_illuminance_lux / (kPi * 300.0), 1.0, 1e-12);
  EXPECT_NEAR(r.sky.solid_angle_sr, 2 * kPi, 1e-12);
  // A uniform neutral map cannot be told from one clipped everywhere: every pixel is at the max.
  EXPECT_EQ(r.defects.near_max_pixels, 256u * 128u);
  EXPECT_TRUE(r.defects.plateau);
}

TEST(Range, TwoLevelMapAndTheFloor) {
  // Sky 10 cd/m², ground 0.5 cd/m² (below the floor, so it counts as 1).
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image img = filled(64, 32, 0.5f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 64; ++x) set(img, x, y, 10.0f);
  const RangeResult r = analyse(img, layout, 1.0);
  EXPECT_DOUBLE_EQ(r.whole.dynamic_range_floor1, 10.0);
  EXPECT_DOUBLE_EQ(r.whole.dynamic_range, 20.0);
  EXPECT_DOUBLE_EQ(r.whole.percentiles[1], 0.5);   // 1 %: ground
  EXPECT_DOUBLE_EQ(r.whole.percentiles[3], 10.0);  // 99 %: sky
  EXPECT_DOUBLE_EQ(r.sky.min, 10.0);
  EXPECT_DOUBLE_EQ(r.sky.dynamic_range_floor1, 1.0);
  EXPECT_NEAR(r.whole.mean, 5.25, 1e-12);
  EXPECT_NEAR(r.horizontal_illuminance_lux, 10.0 * kPi, 1e-12);
  EXPECT_NEAR(r.downward_illuminance_lux, 0.5 * kPi, 1e-12);
}

TEST(Range, NoiseBelowOneNitDoesNotInflateTheRange) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image img = filled(64, 32, 1e-15f);
  set(img, 10, 3, 100.0f);
  const RangeResult r = analyse(img, layout, 1.0);
  EXPECT_DOUBLE_EQ(r.whole.dynamic_range_floor1, 100.0);
  EXPECT_NEAR(r.whole.dynamic_range / 1e17, 1.0, 1e-6);  // float 1e-15 is not exactly 1e-15
}

TEST(Range, SkyWithADiskOfKnownLuminance) {
  // A 3×3 "sun" of 1e6 cd/m² (units × K) on a sky of 5000 cd/m² over a ground of 2000.
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  Image img = filled(512, 256, 20.0f);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 512; ++x) set(img, x, y, 50.0f);
  for (int y = 60; y < 63; ++y)
    for (int x = 300; x < 303; ++x) {
      img.at(0, x, y) = 1.0e4f;
      img.at(1, x, y) = 1.0e4f;
      img.at(2, x, y) = 1.0e4f;
    }
  const RangeResult r = analyse(img, layout, 100.0);
  EXPECT_DOUBLE_EQ(r.whole.max, 1.0e6);
  EXPECT_DOUBLE_EQ(r.whole.min, 2000.0);
  EXPECT_DOUBLE_EQ(r.whole.dynamic_range_floor1, 500.0);
  EXPECT_DOUBLE_EQ(r.sky.dynamic_range_floor1, 200.0);
  EXPECT_DOUBLE_EQ(r.sky.percentiles[2], 5000.0);
  EXPECT_EQ(r.defects.peak_x, 300);
  EXPECT_EQ(r.defects.peak_y, 60);
  EXPECT_TRUE(r.defects.peak_in_sky);
  // Nine neutral pixels at exactly the maximum: that is a plateau, and a neutral peak.
  EXPECT_EQ(r.defects.near_max_pixels, 9u);
  EXPECT_TRUE(r.defects.plateau);
  EXPECT_TRUE(r.defects.neutral_peak);
}

TEST(Range, ColouredPeakIsNotClipping) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image img = filled(64, 32, 1.0f);
  for (int x = 0; x < 10; ++x) {  // ten pixels at the same, non-neutral value
    img.at(0, x, 5) = 900.0f;
    img.at(1, x, 5) = 800.0f;
    img.at(2, x, 5) = 700.0f;
  }
  const RangeResult r = analyse(img, layout, 1.0);
  EXPECT_EQ(r.defects.near_max_pixels, 0u);
  EXPECT_FALSE(r.defects.clipped());
}

TEST(Range, PlateauThresholdAndRisingMaximum) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image img = filled(64, 32, 1.0f);
  // Early rows hold values that a later, higher maximum must prune from the count.
  for (int x = 0; x < 8; ++x) set(img, x, 2, 1000.0f);
  for (int x = 0; x < 3; ++x) set(img, x, 20, 4096.0f);
  set(img, 5, 21, 4093.0f);  // within one half step (4) of 4096
  RangeResult r = analyse(img, layout, 1.0, 4);
  EXPECT_EQ(r.defects.near_max_pixels, 4u);
  EXPECT_TRUE(r.defects.plateau);
  EXPECT_FALSE(r.defects.peak_in_sky);
  r = analyse(img, layout, 1.0, 5);
  EXPECT_FALSE(r.defects.plateau);
}

TEST(Range, HalfCeilingOnlyForHalfFiles) {
  const Layout layout(LayoutKind::kLatLong, 8, 4);
  Image img = filled(8, 4, 1.0f);
  img.at(0, 1, 1) = 65504.0f;
  EXPECT_EQ(analyse(img, layout, 1.0, 4, true).defects.at_half_ceiling, 1u);
  EXPECT_EQ(analyse(img, layout, 1.0, 4, false).defects.at_half_ceiling, 0u);
}

// The required accuracy: on the real lat-long probes the figures agree with an independent
// solid-angle-weighted computation (band solid angles written out here, not taken from Layout)
// within 0.1 %. Why 0.1 %: percentiles are not compared (histogram), and the rest are sums that
// differ only by rounding.
TEST(Range, RealProbesAgreeWithDirectComputation) {
  std::vector<std::string> paths{probe::testing::sample_probe()}, missing;
  for (const char* name : {"venice_sunset_1k.hdr", "adams_place_bridge_1k.hdr", "openexr-images_StageEnvLatLong.exr"}) {
    const std::string p = probe::testing::shared_probe(name);
    (std::filesystem::exists(p) ? paths : missing).push_back(p);
  }
  for (const std::string& path : paths) {
    const std::string& name = path;
    ReadOptions opt;
    Image img = read_image(path, opt);
    const int w = img.width(), h = img.height();
    const Layout layout(LayoutKind::kLatLong, w, h);
    const std::array<double, 3> wts{0.2126, 0.7152, 0.0722};
    RangeAnalysis a(layout, wts);
    a.add_rows(0, h, img.plane(0), img.plane(1), img.plane(2));
    const RangeResult r = a.finish(179.0);
    double e_h = 0, sum_l = 0, sum_o = 0, lmax = 0, lmin = 1e300;
    for (int j = 0; j < h; ++j) {
      const double t0 = kPi * j / h, t1 = kPi * (j + 1) / h;  // zenith angles of the band edges
      const double omega = 2 * kPi / w * (std::cos(t0) - std::cos(t1));
      const double cosw = j < h / 2 ? kPi / w * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)) : 0.0;
      for (int i = 0; i < w; ++i) {
        const double l = 179.0 * (wts[0] * img.at(0, i, j) + wts[1] * img.at(1, i, j) + wts[2] * img.at(2, i, j));
        e_h += l * cosw;
        sum_l += l * omega;
        sum_o += omega;
        lmax = std::max(lmax, l);
        lmin = std::min(lmin, l);
      }
    }
    EXPECT_NEAR(r.horizontal_illuminance_lux / e_h, 1.0, 1e-3) << name;
    EXPECT_NEAR(r.whole.mean / (sum_l / sum_o), 1.0, 1e-3) << name;
    EXPECT_NEAR(r.whole.max / lmax, 1.0, 1e-6) << name;
    EXPECT_NEAR(r.whole.dynamic_range_floor1 / (std::max(lmax, 1.0) / std::max(lmin, 1.0)), 1.0, 1e-6) << name;
  }
  // The sample always ran; say which shared probes could not be checked.
  if (!missing.empty()) GTEST_SKIP() << "checked only the sample; not found: " << missing.front() << " and " << missing.size() - 1 << " more";
}

// A task alongside (a second pass over the same strip) runs once a strip, on any thread count,
// with or without the statistics, and the analysis gives the same bits as without it.
TEST(Range, AddRowsRunsATaskAlongsideTheParts) {
  Image img = filled(64, 32, 0.5f);
  for (int i = 0; i < 64; ++i) set(img, i, i % 32, 1.0f + static_cast<float>(i));
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  for (bool statistics : {true, false}) {
    RangeAnalysis plain(layout, kGrey, 4, false, statistics);
    plain.add_rows(0, 32, img.plane(0), img.plane(1), img.plane(2));
    const RangeResult want = plain.finish(179.0);
    for (int threads : {1, 2, 3}) {
      RangeAnalysis a(layout, kGrey, 4, false, statistics);
      a.set_threads(threads);
      int calls = 0;
      for (int y0 = 0; y0 < 32; y0 += 8) {
        const std::size_t o = static_cast<std::size_t>(y0) * 64;
        a.add_rows(y0, 8, img.plane(0) + o, img.plane(1) + o, img.plane(2) + o, [&] { ++calls; });
      }
      const RangeResult got = a.finish(179.0);
      EXPECT_EQ(calls, 4) << "threads " << threads << " statistics " << statistics;
      EXPECT_EQ(got.horizontal_illuminance_lux, want.horizontal_illuminance_lux);
      EXPECT_EQ(got.whole.mean, want.whole.mean);
      EXPECT_EQ(got.whole.percentiles, want.whole.percentiles);
      EXPECT_EQ(got.defects.peak_luminance, want.defects.peak_luminance);
      EXPECT_EQ(got.defects.max_channel, want.defects.max_channel);
    }
  }
}

}  // namespace
}  // namespace probe
