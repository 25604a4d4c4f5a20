#include "probe/photometry/photometry.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

Image uniform(int w, int h, float v) {
  Image img(w, h);
  for (int c = 0; c < 3; ++c) std::fill(img.plane(c), img.plane(c) + img.pixel_count(), v);
  return img;
}

const std::array<double, 3> kRec709{0.2126729, 0.7151522, 0.0721750};

TEST(Photometry, NitsRulesInDesignOrder) {
  ImageMeta m;
  EXPECT_EQ(choose_nits(m, {}, {}, 1.0).rule, "default-179");
  EXPECT_DOUBLE_EQ(choose_nits(m, {}, {}, 1.0).nits_per_unit, 179.0);
  m.radiance_exposure = 2.0;
  EXPECT_EQ(choose_nits(m, {}, {}, 1.0).rule, "radiance-exposure");
  EXPECT_DOUBLE_EQ(choose_nits(m, {}, {}, 1.0).nits_per_unit, 89.5);
  m.white_luminance = 100.0;
  EXPECT_EQ(choose_nits(m, {}, {}, 1.0).rule, "exr-whiteLuminance");
  m.nits_per_unit = 300.0;
  EXPECT_EQ(choose_nits(m, {}, {}, 1.0).rule, "file-probe:nitsPerUnit");
  const NitsChoice cal = choose_nits(m, {}, 20000.0, 4.0);
  EXPECT_EQ(cal.rule, "calibrate-lux");
  EXPECT_DOUBLE_EQ(cal.nits_per_unit, 5000.0);
  EXPECT_EQ(choose_nits(m, 7.0, {}, 4.0).rule, "option");
  EXPECT_THROW(choose_nits(m, 7.0, 1.0, 4.0), UsageError);
  EXPECT_THROW(choose_nits(m, -1.0, {}, 4.0), UsageError);
  EXPECT_THROW(choose_nits(m, {}, 100.0, 0.0), DataError);
}

TEST(Photometry, UniformSkyGivesPiLTimesKInEveryLayout) {
  // The required accuracy: π·L·K to 1e-9 relative (exact pixel weights).
  struct Case { LayoutKind kind; int w, h; };
  const Case cases[] = {{LayoutKind::kLatLong, 1000, 500}, {LayoutKind::kLatLong, 1002, 501},
                        {LayoutKind::kMirrorBall, 257, 257}, {LayoutKind::kAngular, 256, 256},
                        {LayoutKind::kCubeVCross, 3 * 33, 4 * 33}, {LayoutKind::kCubeHCross, 4 * 32, 3 * 32},
                        {LayoutKind::kCubeStrip, 31, 6 * 31}};
  for (const Case& c : cases) {
    const Layout layout(c.kind, c.w, c.h);
    const Image img = uniform(c.w, c.h, 2.0f);
    const PhotometryPass p = measure(img, layout, kRec709);
    const double k = 179.0;
    const double y = 2.0 * (kRec709[0] + kRec709[1] + kRec709[2]);
    EXPECT_NEAR(p.horizontal_up() * k / (kPi * y * k), 1.0, 1e-9) << layout_name(c.kind);
    EXPECT_NEAR(p.horizontal_down() / (kPi * y), 1.0, 1e-9) << layout_name(c.kind);
    EXPECT_NEAR(p.solid_angle() / (4 * kPi), 1.0, 1e-9) << layout_name(c.kind);
    EXPECT_NEAR(p.mean_luminance(), y, 1e-9 * y) << layout_name(c.kind);
  }
}

TEST(Photometry, StreamedStripsEqualOnePass) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image img(64, 32);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) img.at(1, i, j) = static_cast<float>(i + j);
  const PhotometryPass whole = measure(img, layout, kRec709);
  PhotometryPass strips(layout, kRec709);
  for (int y0 = 0; y0 < 32; y0 += 5) {
    const int n = std::min(5, 32 - y0);
    strips.add_rows(y0, n, img.plane(0) + y0 * 64, img.plane(1) + y0 * 64, img.plane(2) + y0 * 64);
  }
  EXPECT_NEAR(strips.horizontal_up(), whole.horizontal_up(), 1e-12 * whole.horizontal_up());
  EXPECT_NEAR(strips.luminance_integral(), whole.luminance_integral(), 1e-12 * whole.luminance_integral());
}

TEST(Photometry, LatLongFastPathEqualsThePerPixelPath) {
  // An all-ones mask takes the per-pixel path; without it lat-long rows take the row-sum path.
  const Layout layout(LayoutKind::kLatLong, 130, 65);
  Image img(130, 65);
  for (int j = 0; j < 65; ++j)
    for (int i = 0; i < 130; ++i)
      for (int c = 0; c < 3; ++c) img.at(c, i, j) = static_cast<float>(1 + (i * 7 + j * 13 + c) % 17);
  const std::vector<float> ones(130 * 65, 1.0f);
  PhotometryPass slow(layout, kRec709);
  slow.add_rows(0, 65, img.plane(0), img.plane(1), img.plane(2), ones.data());
  const PhotometryPass fast = measure(img, layout, kRec709);
  // Why 1e-13: the same terms summed in another order.
  EXPECT_NEAR(fast.horizontal_up() / slow.horizontal_up(), 1.0, 1e-13);
  EXPECT_NEAR(fast.horizontal_down() / slow.horizontal_down(), 1.0, 1e-13);
  EXPECT_NEAR(fast.luminance_integral() / slow.luminance_integral(), 1.0, 1e-13);
  EXPECT_NEAR(fast.upper_luminance_integral() / slow.upper_luminance_integral(), 1.0, 1e-13);
  EXPECT_NEAR(fast.upper_solid_angle() / slow.upper_solid_angle(), 1.0, 1e-13);
}

TEST(Photometry, NormalIlluminanceOfUniformSkyIsPi) {
  // Any normal sees a hemisphere of a uniform sphere: π L. Pixel-centre cosines on exact solid
  // angles: the error is second order in pixel size (~1e-4 at 512×256).
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  const PhotometryPass p = measure(uniform(512, 256, 1.0f), layout, {0.0, 1.0, 0.0}, Vec3(1, 1, 0));
  EXPECT_NEAR(p.normal_illuminance() / kPi, 1.0, 1e-4);
}

TEST(Photometry, MaskRestrictsTheIntegral) {
  const Layout layout(LayoutKind::kLatLong, 8, 4);
  Image img = uniform(8, 4, 1.0f);
  std::vector<float> mask(32, 0.0f);
  for (int i = 0; i < 8; ++i) mask[i] = 1.0f;  // top row only
  PhotometryPass p(layout, {0.0, 1.0, 0.0});
  p.add_rows(0, 4, img.plane(0), img.plane(1), img.plane(2), mask.data());
  EXPECT_NEAR(p.solid_angle(), 2 * kPi * (1 - std::cos(kPi / 4)), 1e-12);
}

}  // namespace
}  // namespace probe
