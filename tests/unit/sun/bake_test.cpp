// Baking a light as a disk: its illuminance measured back through photometry's pixel weights
// and through the extraction (independent code paths), its colour, size and luminance against
// the uniform-disk formula of daylight.h.
#include "probe/sun/bake.h"

#include "probe/colour/colorspace.h"
#include "probe/sky/daylight.h"
#include "probe/core/error.h"
#include "probe/sun/extract.h"
#include "probe/photometry/photometry.h"
#include "probe/photometry/range.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

constexpr double kK = 179.0;
const std::array<double, 3> kW = luminance_weights(Chromaticities{});

Light sun_at(double azimuth_deg, double elevation_deg, double lux) {
  Light l;
  l.azimuth_deg = azimuth_deg;
  l.elevation_deg = elevation_deg;
  l.direction = direction_from_deg(azimuth_deg, elevation_deg);
  l.illuminance_lux = lux;
  const double y = kW[0] * 1.04 + kW[1] * 1.0 + kW[2] * 0.9;
  l.rgb_irradiance = {lux / kK * 1.04 / y, lux / kK / y, lux / kK * 0.9 / y};
  return l;
}

// A uniform sky of 1 unit (179 cd/m²): the disk goes on top of it.
Image grey(const Layout& layout) {
  Image img(layout.width(), layout.height());
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < layout.height(); ++j)
      for (int i = 0; i < layout.width(); ++i) img.at(c, i, j) = layout.valid(i, j) ? 1.0f : 0.0f;
  return img;
}

TEST(Bake, DiskCarriesTheLightsIlluminance) {
  const double r = sun_angular_diameter_rad() / 2.0;
  for (LayoutKind kind : {LayoutKind::kLatLong, LayoutKind::kCubeVCross, LayoutKind::kMirrorBall}) {
    int w = 0, h = 0;
    default_size(kind, 2048, &w, &h);
    const Layout layout(kind, w, h);
    for (double el : {12.0, 47.0, 83.0}) {
      const Light sun = sun_at(31.0, el, 88000.0);
      Image img = grey(layout);
      const PhotometryPass before = measure(img, layout, kW, sun.direction);
      const BakedDisk b = bake_light(sun, r, layout, kW, kK, &img);
      const PhotometryPass after = measure(img, layout, kW, sun.direction);
      // Facing the light: within the disk n·d ≥ cos 0.27° = 1 − 1.1e-5, so the photometric
      // normal integral equals E⊥ to 1.1e-5 (plus float rounding of the pixels, 1e-7).
      const double normal = (after.normal_illuminance() - before.normal_illuminance()) * kK;
      EXPECT_NEAR(normal / sun.illuminance_lux, 1.0, 2e-5) << layout_name(kind) << " " << el << "°";
      // Horizontal: E⊥ sin e, to the disk's centroid. disk_coverage sub-samples a 2k sun's
      // pixels 6 × 6, which leaves the centroid within ~0.02 px (0.003° of a 0.18° pixel):
      // cot 12° × 5e-5 rad = 2.5e-4 relative at 12°, less higher up.
      const double horizontal = (after.horizontal_up() - before.horizontal_up()) * kK;
      EXPECT_NEAR(horizontal / (sun.illuminance_lux * std::sin(el * kDeg)), 1.0, 3e-4)
          << layout_name(kind) << " " << el << "°";
      // A uniform disk of E⊥: L = E⊥ / (π sin² r) (daylight.h), the formula the bake does not use.
      EXPECT_NEAR(b.luminance_nits / sun_disk_luminance_nits(sun.illuminance_lux, r), 1.0, 1e-4);
      EXPECT_NEAR(b.solid_angle_sr, disk_solid_angle_sr(r), 1e-15);
      EXPECT_NEAR(b.radius_deg, 0.2665, 1e-4);
      // Colour of the light: the pixel ratios of its rgb_irradiance.
      EXPECT_NEAR(b.rgb[0] / b.rgb[1], 1.04, 1e-12);
      EXPECT_NEAR(b.rgb[2] / b.rgb[1], 0.9, 1e-12);
      EXPECT_GT(b.pixels, 4);
      EXPECT_FALSE(b.rows.empty());
    }
  }
}

TEST(Bake, ExtractionFindsTheBakedSunAgain) {
  // The extractor (extract.h) on a baked map: the same light back, within its own bounds (a quarter
  // pixel, 0.5 % of E⊥).
  const Layout layout(LayoutKind::kLatLong, 1024, 512);
  Image img = grey(layout);
  const Light sun = sun_at(-123.0, 38.0, 95000.0);
  bake_light(sun, 0.2665 * kDeg, layout, kW, kK, &img);
  ExtractOptions eo;
  eo.nits_per_unit = kK;
  const ExtractResult res = extract_sources(&img, layout, kW, DefectReport{}, eo);
  ASSERT_FALSE(res.sources.empty());
  const Light& got = res.sources[0].light;
  EXPECT_EQ(got.kind, "sun");
  EXPECT_NEAR(got.illuminance_lux / sun.illuminance_lux, 1.0, 0.005);
  EXPECT_LT(std::acos(std::min(1.0, got.direction.dot(sun.direction))) / kDeg, 0.088);
}

TEST(Bake, LargerDiskSameEnergy) {
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  Image small = grey(layout), large = grey(layout);
  const Light sun = sun_at(0.0, 60.0, 50000.0);
  const BakedDisk a = bake_light(sun, 0.5 * kDeg, layout, kW, kK, &small);
  const BakedDisk b = bake_light(sun, 3.0 * kDeg, layout, kW, kK, &large);
  EXPECT_GT(b.pixels, a.pixels * 10);
  // Within 3° of the light n·d ≥ 0.9986: normal integrals agree to 1.4e-3 of E⊥ at worst.
  const double ea = measure(small, layout, kW, sun.direction).normal_illuminance();
  const double eb = measure(large, layout, kW, sun.direction).normal_illuminance();
  EXPECT_NEAR(ea / eb, 1.0, 1.4e-3);
  EXPECT_NEAR(b.luminance_nits / sun_disk_luminance_nits(50000.0, 3.0 * kDeg), 1.0, 1e-3);
}

TEST(Bake, BadInput) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image img = grey(layout);
  const Light sun = sun_at(0.0, 30.0, 1000.0);
  EXPECT_THROW(bake_light(sun, 0.0, layout, kW, kK, &img), UsageError);
  EXPECT_THROW(bake_light(sun, 25.0 * kDeg, layout, kW, kK, &img), UsageError);
  Light no_colour = sun;
  no_colour.rgb_irradiance = {0.0, 0.0, 0.0};  // neutral then
  const BakedDisk b = bake_light(no_colour, 2.0 * kDeg, layout, kW, kK, &img);
  EXPECT_NEAR(b.rgb[0], b.rgb[2], 1e-12 * b.rgb[0]);
  Light negative = sun;
  negative.rgb_irradiance = {-1.0, 0.0, 0.0};
  EXPECT_THROW(bake_light(negative, 2.0 * kDeg, layout, kW, kK, &img), DataError);
}

}  // namespace
}  // namespace probe
