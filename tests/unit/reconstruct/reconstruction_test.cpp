// The reconstruction's steps (probe/reconstruct/reconstruction.h) on skies rendered with known truth: the
// computed sun against the extracted one, the scale to RP-21's absolute daylight (its eqs. 19 and
// 22 evaluated here from IES RP-21-1984, not by the library) or to the map, and the lights
// document rescaled to the new nits per unit.
#include "probe/reconstruct/reconstruction.h"

#include "probe/core/error.h"
#include "probe/sky/sky_render.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

const std::array<double, 3> kRec709{0.2126, 0.7152, 0.0722};

// RP-21 clear sky (IES RP-21-1984; docs/formulas.md §3): E_kh = 0.8 + 15.5 √sin α klx (eq. 22);
// E_dn = E_xt exp(−0.21 m), E_xt = 127.5 [1 + 0.034 cos(2π(J − 2)/365)] klx (eqs. 15, 19), m by
// Kasten & Young 1989 at the zenith angle Z = 90° − α.
double rp21_clear_sky_lux(double alpha_deg) { return 800.0 + 15500.0 * std::sqrt(std::sin(alpha_deg * kDeg)); }
double rp21_clear_direct_normal_lux(double alpha_deg, int doy) {
  const double z = 90.0 - alpha_deg;
  const double m = 1.0 / (std::cos(z * kDeg) + 0.50572 * std::pow(96.07995 - z, -1.6364));
  return 127500.0 * (1.0 + 0.034 * std::cos(2.0 * kPi * (doy - 2) / 365.0)) * std::exp(-0.21 * m);
}

struct Rendered {
  Image img;
  SkyTruth truth;
};
// A CIE sky without its sun (a cut probe) at zenith luminance `zenith` (cd/m²), 179 cd/m² a unit.
Rendered render(const Layout& layout, const SkySpec& sky, const Vec3& sun, double zenith) {
  SkyRenderSpec s;
  s.sky = sky;
  s.sun_direction = sun;
  s.zenith_luminance_nits = zenith;
  s.sun_direct_normal_lux = 0.0;
  Rendered r;
  r.truth = render_sky(layout, s, &r.img);
  return r;
}

CaptureContext capture(double compass_azimuth_deg, double elevation_deg, double orientation_deg) {
  CaptureContext c;
  c.sun.azimuth_deg = compass_azimuth_deg;
  c.sun.zenith_deg = 90.0 - elevation_deg;
  c.sun_elevation_deg = elevation_deg;
  c.orientation_deg = orientation_deg;
  return c;
}

// compass = map + orientation (docs/conventions.md); beyond 2° a warning; beyond 10° the extracted
// light is not the sun when time and orientation were given, and a data error when either was
// derived from it.
TEST(SkyReconstruction, TheComputedSunIsTurnedByTheOrientation) {
  CaptureContext c = capture(194.34, 39.89, 30.0);
  const ReconstructedSun s = reconstruct_sun(c, direction_from_deg(164.34, 39.89), "p.exr");
  double az = 0, el = 0;
  azimuth_elevation_deg(s.direction, &az, &el);
  EXPECT_NEAR(az, 164.34, 1e-9);
  EXPECT_NEAR(el, 39.89, 1e-9);
  ASSERT_TRUE(s.difference_deg);
  EXPECT_NEAR(*s.difference_deg, 0.0, 1e-6);
  EXPECT_TRUE(s.extracted_is_sun);
  EXPECT_TRUE(s.warning.empty());
  // 5° higher: warned, still the sun.
  const ReconstructedSun w = reconstruct_sun(c, direction_from_deg(164.34, 44.89), "p.exr");
  EXPECT_NEAR(*w.difference_deg, 5.0, 1e-9);
  EXPECT_TRUE(w.extracted_is_sun);
  EXPECT_EQ(w.warning.rfind("the computed sun is 5.00 degrees from the extracted one", 0), 0u) << w.warning;
  // 15° higher, time and orientation given: another light (a gap in the leaves); the sun is placed.
  const ReconstructedSun far = reconstruct_sun(c, direction_from_deg(164.34, 54.89), "p.exr");
  EXPECT_FALSE(far.extracted_is_sun);
  EXPECT_NEAR(angle_between_deg(far.direction, s.direction), 0.0, 1e-9);
  EXPECT_NE(far.warning.find("stays a bright source"), std::string::npos) << far.warning;
  // No extracted sun: placed by the solar position alone.
  const ReconstructedSun none = reconstruct_sun(c, std::nullopt, "p.exr");
  EXPECT_FALSE(none.difference_deg);
  EXPECT_NEAR(angle_between_deg(none.direction, s.direction), 0.0, 1e-9);
  EXPECT_NE(none.placed.find("no sun was extracted"), std::string::npos) << none.placed;
  // The orientation derived from that light: it cannot also be not the sun.
  c.derived.push_back("orientation 30°: derived from the extracted sun's map azimuth");
  EXPECT_THROW(reconstruct_sun(c, direction_from_deg(164.34, 54.89), "p.exr"), DataError);
}

// Scaled to the model, the map's sky gets RP-21's clear-sky horizontal illuminance and the sun
// its direct normal illuminance, whatever the map's exposure; scaled to the map, the map's nits
// stay and the sun follows the map's zenith luminance.
TEST(SkyReconstruction, TheScaleIsRp21sDaylightOrTheMaps) {
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  const double alpha = 40.0;
  const int doy = 172;
  const Vec3 sun = direction_from_deg(30.0, alpha);
  const SkySpec sky = SkySpec::cie_standard(12);
  const double zenith = 3000.0;  // cd/m² at 179 per unit: not RP-21's own
  Rendered r = render(layout, sky, sun, zenith);
  ReconstructOptions o;
  o.sky = "cie:12";
  const auto samples = probe_sky_samples(r.img, layout, kRec709, 179.0, sun, o);
  ASSERT_GT(samples.size(), 3000u);
  EXPECT_FALSE(fit_probe_sky(samples, sun, o, "p.exr"));
  Image img = r.img;
  const SkyReconstruction m = reconstruct_sky(&img, layout, kRec709, 179.0, sun, alpha, doy, samples, std::nullopt, o,
                                              "p.exr");
  EXPECT_EQ(m.condition, IesSky::kClear);  // CIE type 12 is a clear sky
  EXPECT_EQ(m.calibration_how, "auto");
  // Why 1e-3: the render is the same model at pixel centres, in float.
  EXPECT_NEAR(m.calibration.zenith_nits / zenith, 1.0, 1e-3);
  // Why 1 %: the map's horizontal illuminance is a sum over the pixels of a 512 × 256 latlong, each
  // at its centre's luminance, where E_h/L_z is the model's exact integral.
  EXPECT_NEAR(m.sky_horizontal_lux / rp21_clear_sky_lux(alpha), 1.0, 0.01);
  EXPECT_NEAR(m.sky_zenith_nits * r.truth.horizontal_factor_sr / rp21_clear_sky_lux(alpha), 1.0, 1e-6);
  // Why 1e-6: the same formula, evaluated independently (the constants have 4–6 digits).
  EXPECT_NEAR(m.sun_illuminance_lux / rp21_clear_direct_normal_lux(alpha, doy), 1.0, 1e-6);
  EXPECT_NEAR(m.nits_per_unit / (179.0 * m.sky_zenith_nits / zenith), 1.0, 1e-3);
  EXPECT_EQ(m.replaced_pixels, 0u);

  o.scale_to_model = false;
  o.sky_pixel = "100,40";
  img = r.img;
  const SkyReconstruction p = reconstruct_sky(&img, layout, kRec709, 179.0, sun, alpha, doy, samples, std::nullopt, o,
                                              "p.exr");
  EXPECT_EQ(p.calibration_how, "--sky-pixel");
  EXPECT_EQ(p.calibration.x, 100);
  EXPECT_DOUBLE_EQ(p.nits_per_unit, 179.0);
  EXPECT_NEAR(p.sky_zenith_nits / zenith, 1.0, 1e-3);
  EXPECT_NEAR(p.sun_illuminance_lux / (rp21_clear_direct_normal_lux(alpha, doy) * zenith / m.model_zenith_nits), 1.0,
              1e-3);
  // Why 1 %: as above; here the map's own sky, zenith × E_h/L_z.
  EXPECT_NEAR(p.sky_horizontal_lux / r.truth.sky_horizontal_lux, 1.0, 0.01);

  // Replacing the whole sky by the calibrated model changes every row above the horizon.
  o.replace = ReplaceSky::kAll;
  img = r.img;
  const SkyReconstruction a = reconstruct_sky(&img, layout, kRec709, 179.0, sun, alpha, doy, samples, std::nullopt, o,
                                              "p.exr");
  EXPECT_EQ(a.replaced_rows.size(), 128u);
  EXPECT_EQ(a.replaced_pixels, 128u * 512u);
  o.sky_pixel = "100";
  EXPECT_THROW(reconstruct_sky(&img, layout, kRec709, 179.0, sun, alpha, doy, samples, std::nullopt, o, "p.exr"),
               UsageError);
}

// The lights: other lights from the document's K to the output's, the sun replaced (its colour
// kept, its Y the new illuminance over the new K) with the map's value and direction kept in extra.
TEST(SkyReconstruction, TheLightsFollowTheNewScale) {
  LightsDocument doc;
  doc.probe.nits_per_unit = 100.0;  // the cut's K, not the probe's 179
  Light lamp;
  lamp.kind = "bright-source";
  lamp.illuminance_lux = 1000.0;
  Light sun;
  sun.illuminance_lux = 50000.0;
  sun.rgb_irradiance = {1.0, 2.0, 3.0};
  sun.direction = direction_from_deg(160.0, 38.0);
  Light weak = sun;
  weak.illuminance_lux = 10.0;
  doc.lights = {lamp, weak, sun};
  EXPECT_EQ(find_sun(doc), 2);  // the brightest sun

  SkyReconstruction r;
  r.nits_per_unit_in = 179.0;
  r.nits_per_unit = 358.0;
  r.sun_illuminance_lux = 90000.0;
  r.sky_horizontal_lux = 20000.0;
  const Vec3 new_sun = direction_from_deg(164.34, 39.89);
  const double map_e = rescale_lights(&doc, 2, kRec709, new_sun, r);
  EXPECT_DOUBLE_EQ(map_e, 50000.0 * 179.0 / 100.0);
  EXPECT_DOUBLE_EQ(doc.lights[0].illuminance_lux, 1000.0 * 358.0 / 100.0);
  EXPECT_DOUBLE_EQ(doc.lights[1].illuminance_lux, 10.0 * 358.0 / 100.0);
  const Light& s = doc.lights[2];
  EXPECT_DOUBLE_EQ(s.illuminance_lux, 90000.0);
  const auto& c = s.rgb_irradiance;
  EXPECT_NEAR(kRec709[0] * c[0] + kRec709[1] * c[1] + kRec709[2] * c[2], 90000.0 / 358.0, 1e-9);
  EXPECT_NEAR(c[1] / c[0], 2.0, 1e-12);
  EXPECT_NEAR(c[2] / c[0], 3.0, 1e-12);
  EXPECT_NEAR(s.azimuth_deg, 164.34, 1e-9);
  EXPECT_NEAR(s.elevation_deg, 39.89, 1e-9);
  EXPECT_DOUBLE_EQ(s.extra["map_illuminance_lux"].get<double>(), 89500.0);
  EXPECT_NEAR(s.extra["extracted_direction"][1].get<double>(), std::sin(38.0 * kDeg), 1e-12);
  EXPECT_DOUBLE_EQ(doc.probe.nits_per_unit, 358.0);
  EXPECT_DOUBLE_EQ(*doc.sky_horizontal_lux, 20000.0);
}

// A mask's first channel above 0.5 marks what is not sky; another size than the probe's is refused.
TEST(SkyReconstruction, AMaskMarksWhatIsNotSky) {
  Image probe(4, 2), mask(4, 2);
  const float first[] = {0.0f, 0.5f, 0.51f, 1.0f, 2.0f, -1.0f, 0.25f, 0.75f};
  for (int n = 0; n < 8; ++n) {
    mask.plane(0)[n] = first[n];
    mask.plane(1)[n] = 1.0f;  // the other channels do not count
  }
  const std::vector<unsigned char> expected{0, 0, 1, 1, 1, 0, 0, 1};
  EXPECT_EQ(sky_mask(mask, probe, "m.exr"), expected);
  try {
    sky_mask(Image(2, 1), probe, "m.exr");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "\"m.exr\": the mask is 2x1, the probe 4x2");
  }
}

}  // namespace
}  // namespace probe
