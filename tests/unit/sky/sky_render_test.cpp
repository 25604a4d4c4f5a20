#include "probe/sky/sky_render.h"

#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

const std::array<double, 3> kRec709{0.2126390, 0.7151687, 0.0721923};

TEST(SkyRender, DiskCoverageSumsToTheDiskInEveryLayoutAndSize) {
  const double r = 0.2665 * kPi / 180.0;
  const double disk = 2 * kPi * (1 - std::cos(r));
  struct Case { LayoutKind kind; int w, h; };
  for (const Case& c : {Case{LayoutKind::kLatLong, 64, 32}, Case{LayoutKind::kLatLong, 4096, 2048},
                        Case{LayoutKind::kCubeVCross, 96, 128}, Case{LayoutKind::kMirrorBall, 300, 300}}) {
    const Layout layout(c.kind, c.w, c.h);
    const auto cov = disk_coverage(layout, direction_from_deg(30.0, 20.0), r);
    ASSERT_FALSE(cov.empty());
    double sum = 0;
    for (const auto& p : cov) sum += p.coverage * layout.solid_angle(p.x, p.y);
    EXPECT_NEAR(sum / disk, 1.0, 1e-12) << layout_name(c.kind) << " " << c.w;
  }
}

TEST(SkyRender, OvercastSkyMatchesItsAnalyticIlluminance) {
  // CIE overcast: E_h = 7π/9 L_z. Why 1e-4: 2×2 samples per pixel of a smooth sky at 1024.
  const Layout layout(LayoutKind::kLatLong, 1024, 512);
  SkyRenderSpec s;
  s.sky = SkySpec::simple(SkyKind::kCieOvercast);
  s.sun_direction = direction_from_deg(0, 45);
  s.zenith_luminance_nits = 1000.0;
  s.ground_albedo = 0.0;
  Image img;
  const SkyTruth t = render_sky(layout, s, &img);
  EXPECT_NEAR(t.sky_horizontal_lux / (1000.0 * 7 * kPi / 9), 1.0, 1e-9);
  const PhotometryPass p = measure(img, layout, kRec709);
  EXPECT_NEAR(p.horizontal_up() * 179.0 / t.sky_horizontal_lux, 1.0, 1e-4);
  EXPECT_EQ(*img.meta.nits_per_unit, 179.0);
}

TEST(SkyRender, SunEnergyIsExactAndGroundIsLambertian) {
  const Layout layout(LayoutKind::kLatLong, 128, 64);  // 2.8° pixels: the sun is sub-pixel
  SkyRenderSpec s;
  s.sky = SkySpec::simple(SkyKind::kCieOvercast);
  s.sun_direction = direction_from_deg(10, 35);
  s.zenith_luminance_nits = 0.0;  // sun and ground only
  s.sun_direct_normal_lux = 80000.0;
  s.ground_albedo = 0.25;
  Image img;
  const SkyTruth t = render_sky(layout, s, &img);
  EXPECT_NEAR(t.ground_luminance_nits, 0.25 * 80000.0 * std::sin(35 * kPi / 180) / kPi, 1e-9);
  const PhotometryPass p = measure(img, layout, kRec709);
  // ∫ L dΩ = E_dn + the ground's π·L_g·2 (2π sr of uniform ground); the weights sum to 1 to 1e-6.
  const double expected = 80000.0 + t.ground_luminance_nits * 2 * kPi;
  EXPECT_NEAR(p.luminance_integral() * 179.0 / expected, 1.0, 1e-5);
  EXPECT_NEAR(p.horizontal_down() * 179.0 / (kPi * t.ground_luminance_nits), 1.0, 1e-5);
}

TEST(SkyRender, DefectsClipScaleAndOcclude) {
  const Layout layout(LayoutKind::kLatLong, 256, 128);
  SkyRenderSpec s;
  s.sun_direction = direction_from_deg(0, 30);
  s.zenith_luminance_nits = 5000.0;
  s.sun_direct_normal_lux = 90000.0;
  Image img;
  render_sky(layout, s, &img);
  Image clipped = img;
  CaptureDefects d;
  d.clip_max = 50.0;
  d.exposure_ev = 1.0;
  apply_defects(layout, d, 1.0, &clipped);
  float mx = 0;
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i) mx = std::max(mx, clipped.plane(c)[i]);
  EXPECT_EQ(mx, 50.0f);
  EXPECT_FLOAT_EQ(clipped.at(1, 5, 120), std::min(50.0f, 2.0f * img.at(1, 5, 120)));
  Image built = img;
  CaptureDefects b;
  b.buildings_deg = 20.0;
  apply_defects(layout, b, 1.0, &built);
  // Just above the horizon every column is a building (≥ 30 % of 20°); at 60° none is.
  EXPECT_EQ(built.at(0, 17, 62), 0.5f);
  EXPECT_EQ(built.at(0, 17, 21), img.at(0, 17, 21));
}

}  // namespace
}  // namespace probe
