// Reconstruction helpers (probe/reconstruct/sky_samples.h): equal-area sky samples, the calibration through a
// sky point, the time of day from the sun's elevation, the model's absolute scale against the RP-21
// tables, and replacing occluded sky. Skies from sky_render.h, whose truth is known exactly.
#include "probe/reconstruct/sky_samples.h"

#include "probe/core/error.h"
#include "probe/photometry/lights.h"
#include "probe/sky/sky_render.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

const std::array<double, 3> kRec709{0.2126, 0.7152, 0.0722};

Image render(const Layout& layout, const SkySpec& sky, const Vec3& sun, double zenith, const CaptureDefects& d) {
  SkyRenderSpec s;
  s.sky = sky;
  s.sun_direction = sun;
  s.zenith_luminance_nits = zenith;
  s.sun_direct_normal_lux = 90000.0;
  Image img;
  const SkyTruth t = render_sky(layout, s, &img);
  if (d.any()) apply_defects(layout, d, t.ground_luminance_nits / s.nits_per_unit, &img);
  return img;
}

TEST(Reconstruct, SamplesAreEqualAreaAndHonourTheExclusions) {
  const Layout layout(LayoutKind::kLatLong, 1024, 512);
  const Vec3 sun = direction_from_deg(30.0, 40.0);
  const Image img = render(layout, SkySpec::cie_standard(12), sun, 3000.0, {});
  SkySampleOptions o;
  o.sun = sun;
  o.sun_exclusion_deg = 10.0;
  o.min_elevation_deg = 0.0;
  const auto s = sample_sky(img, layout, kRec709, 179.0, o);
  int above30 = 0;
  for (const auto& x : s) {
    EXPECT_GE(x.direction.y, 0.0);
    EXPECT_GT(angle_between_deg(x.direction, sun), 10.0 - 0.3);  // pixel centres: within a pixel (0.35°)
    above30 += x.direction.y > 0.5;
  }
  // Why: the hemisphere above 30° is exactly half its area (1 − sin 30°), less the sun's 10° cap
  // (1.5 % of the hemisphere, all above 30°); ±2 % for 4,000 points and pixel snapping.
  const double cap = (1.0 - std::cos(10.0 * kPi / 180.0));
  EXPECT_NEAR(above30 / static_cast<double>(s.size()), (0.5 - cap) / (1.0 - cap), 0.02);
  EXPECT_GT(s.size(), 3500u);
  // A mask removes exactly its pixels.
  std::vector<unsigned char> mask(img.pixel_count(), 0);
  for (int j = 0; j < 128; ++j)
    for (int i = 0; i < 1024; ++i) mask[static_cast<std::size_t>(j) * 1024 + i] = 1;  // above 45°
  o.mask = &mask;
  for (const auto& x : sample_sky(img, layout, kRec709, 179.0, o)) EXPECT_LE(x.direction.y, std::sin(kPi / 4) + 1e-3);
}

// Why 1e-3: the render evaluates each sky pixel at its centre in float; the model is the same
// formula, so only float rounding and half-pixel direction differences remain.
TEST(Reconstruct, CalibrationAtAPixelGivesTheZenithLuminance) {
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  const Vec3 sun = direction_from_deg(-60.0, 25.0);
  const SkySpec sky = SkySpec::cie_standard(12);
  const Image img = render(layout, sky, sun, 5000.0, {});
  const SkyModel model(sky, sun);
  for (auto [x, y] : {std::pair{100, 50}, {300, 10}, {450, 120}}) {
    const auto c = calibrate_at_pixel(img, layout, kRec709, 179.0, model, x, y);
    EXPECT_NEAR(c.zenith_nits / 5000.0, 1.0, 1e-3) << x << "," << y;
  }
  EXPECT_THROW(calibrate_at_pixel(img, layout, kRec709, 179.0, model, 100, 200), DataError);  // ground
  EXPECT_THROW(calibrate_at_pixel(img, layout, kRec709, 179.0, model, 600, 10), DataError);   // outside
}

// The click made automatically, with 40 % of the sky hidden by dark occluders: the median of
// map/model sits among the visible sky's exact ratios.
TEST(Reconstruct, AutomaticCalibrationIgnoresOccluders) {
  const Layout layout(LayoutKind::kLatLong, 1024, 512);
  const Vec3 sun = direction_from_deg(130.0, 59.0);
  CaptureDefects d;
  d.buildings_deg = 12.0;
  d.trees_fraction = 0.3;
  d.clip_max = 1e5;
  const SkySpec sky = SkySpec::cie_standard(12);
  const Image img = render(layout, sky, sun, 4600.0, d);
  SkySampleOptions o;
  o.sun = sun;
  o.clip_level = 0.999e5;
  const auto s = sample_sky(img, layout, kRec709, 179.0, o);
  const auto c = calibrate_auto(s, SkyModel(sky, sun));
  EXPECT_NEAR(c.zenith_nits / 4600.0, 1.0, 1e-3);
  EXPECT_GT(c.direction.y, std::sin(10.0 * kPi / 180.0));
  EXPECT_GT(angle_between_deg(c.direction, sun), 10.0);
  EXPECT_GT(c.samples_used, 1000);
  EXPECT_THROW(calibrate_auto({}, SkyModel(sky, sun)), DataError);
}

// Independent numbers: RP-21's own zenith-luminance table (IES RP-21-1984 eq. (25)) against
// our model scale E_kh / (E_h/L_z) for the 1973 clear sky; they agree to 0.2 % (docs/formulas.md
// §3.2).
TEST(Reconstruct, ModelZenithLuminanceMatchesTheRp21Table) {
  for (double el : {10.0, 20.0, 30.0, 45.0, 60.0, 75.0}) {
    const double a = el * kPi / 180.0;
    const SkyModel m(ies_sky_spec(IesSky::kClear), direction_from_deg(0.0, el));
    EXPECT_NEAR(model_zenith_nits(m, IesSky::kClear, a) / ies_zenith_luminance_nits(IesSky::kClear, a), 1.0, 0.003)
        << el;
    const SkyModel p(ies_sky_spec(IesSky::kPartlyCloudy), direction_from_deg(0.0, el));
    EXPECT_NEAR(model_zenith_nits(p, IesSky::kPartlyCloudy, a) /
                    ies_zenith_luminance_nits(IesSky::kPartlyCloudy, a), 1.0, 0.003)
        << el;
  }
  EXPECT_EQ(daylight_condition(SkySpec::cie_standard(12)), IesSky::kClear);
  EXPECT_EQ(daylight_condition(SkySpec::cie_standard(11)), IesSky::kClear);
  EXPECT_EQ(daylight_condition(SkySpec::cie_standard(10)), IesSky::kPartlyCloudy);
  EXPECT_EQ(daylight_condition(ies_sky_spec(IesSky::kClear)), IesSky::kClear);
  EXPECT_EQ(daylight_condition(ies_sky_spec(IesSky::kPartlyCloudy)), IesSky::kPartlyCloudy);
}

// The time of day from the sun's elevation (required: within 2 minutes): the instants found for
// the elevation at known times are those times, the right one chosen by azimuth or by morning.
TEST(Reconstruct, TimeOfDayFromTheSunsElevation) {
  Site bryansk;
  bryansk.latitude_deg = 53.27096;
  bryansk.longitude_deg = 34.32143;
  UtcInstant day;
  day.year = 2005, day.month = 6, day.day = 20, day.hour = 21;  // local midnight (UTC+3)
  for (int hour : {4, 6, 9, 13}) {
    UtcInstant t = day;
    t.day = 21, t.hour = hour;
    const SolarPosition p = solar_position(t, bryansk);
    const auto crossings = times_at_elevation(day, 24.0, bryansk, 90.0 - p.zenith_deg);
    ASSERT_EQ(crossings.size(), 2u);
    const int k = choose_crossing(crossings, p.azimuth_deg, std::nullopt);
    ASSERT_GE(k, 0);
    const double dt_s = (julian_day(crossings[k].utc) - julian_day(t)) * 86400.0;
    EXPECT_LT(std::abs(dt_s), 1.0) << hour;  // SPA solved to 0.01 s; the 2-minute bound is generous
    EXPECT_EQ(choose_crossing(crossings, std::nullopt, hour < 10), k);
    EXPECT_EQ(choose_crossing(crossings, std::nullopt, std::nullopt), -1);  // ambiguous: say so
  }
  EXPECT_EQ(choose_crossing({}, 180.0, true), -1);
}

// The day searched: the local day in the zone, or the mean solar day without one. For Bryansk
// (UTC+4 in 2005 summer, mean solar time UTC+2:17) both hold the whole daylight arc of 21 June.
TEST(Reconstruct, CrossingsOnTheLocalOrMeanSolarDay) {
  Site bryansk;
  bryansk.latitude_deg = 53.27096;
  bryansk.longitude_deg = 34.32143;
  UtcInstant date;
  date.year = 2005, date.month = 6, date.day = 21, date.hour = 17;  // the time is ignored
  std::string w1, w2;
  const auto a = crossings_on_day(date, "Europe/Moscow", bryansk, 40.0, &w1);
  const auto b = crossings_on_day(date, "", bryansk, 40.0, &w2);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR((julian_day(a[k].utc) - julian_day(b[k].utc)) * 86400.0, 0.0, 0.05);
  EXPECT_TRUE(a[0].rising);
  EXPECT_FALSE(a[1].rising);
  EXPECT_EQ(w1, "the local day in Europe/Moscow");
  EXPECT_EQ(w2, "the mean solar day at longitude 34.321");
  // The sun never reaches 70° at 53° N (at most 90 − 53.3 + 23.4 = 60.2°).
  EXPECT_TRUE(crossings_on_day(date, "Europe/Moscow", bryansk, 70.0).empty());
  EXPECT_THROW(crossings_on_day(date, "Mars/Olympus", bryansk, 40.0), UsageError);
}

TEST(Reconstruct, AngleBetweenIsPreciseForSmallAngles) {
  EXPECT_NEAR(angle_between_deg(direction_from_deg(0, 30), direction_from_deg(0, 30.001)), 0.001, 1e-9);
  EXPECT_NEAR(angle_between_deg(Vec3(1, 0, 0), Vec3(0, 2, 0)), 90.0, 1e-12);
}

TEST(Reconstruct, ReplaceSkyFillsOccludersOrEverythingFromTheModel) {
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  const Vec3 sun = direction_from_deg(0.0, 40.0);
  const SkySpec sky = SkySpec::cie_standard(12);
  const Image clean = render(layout, sky, sun, 3000.0, {});
  CaptureDefects d;
  d.buildings_deg = 20.0;
  Image img = render(layout, sky, sun, 3000.0, d);
  const SkyModel model(sky, sun);
  const std::array<double, 3> grey{1.0, 1.0, 1.0};
  std::size_t n = 0;
  Image masked = img;
  const auto rows = replace_sky(&masked, layout, kRec709, 179.0, model, 3000.0, grey, ReplaceSky::kMasked, nullptr,
                                0.8, &n);
  EXPECT_GT(n, 0u);
  EXPECT_FALSE(rows.empty());
  // Every building pixel (lit ground, about 0.6 × the sky behind it) is now sky with the model's
  // luminance; no other pixel changed.
  for (int j = 0; j < 128; ++j)
    for (int i = 0; i < 512; i += 7) {
      const double y = kRec709[0] * masked.at(0, i, j) + kRec709[1] * masked.at(1, i, j) + kRec709[2] * masked.at(2, i, j);
      const double yc = kRec709[0] * clean.at(0, i, j) + kRec709[1] * clean.at(1, i, j) + kRec709[2] * clean.at(2, i, j);
      if (img.at(1, i, j) != clean.at(1, i, j)) {
        EXPECT_NEAR(y / yc, 1.0, 2e-3) << i << "," << j;
      } else {
        EXPECT_EQ(masked.at(1, i, j), img.at(1, i, j));
      }
    }
  Image all = img;
  replace_sky(&all, layout, kRec709, 179.0, model, 3000.0, grey, ReplaceSky::kAll, nullptr, 0.5, &n);
  EXPECT_EQ(n, 512u * 128u);
  Image none = img;
  EXPECT_TRUE(replace_sky(&none, layout, kRec709, 179.0, model, 3000.0, grey, ReplaceSky::kNone, nullptr, 0.5, &n).empty());
  EXPECT_EQ(n, 0u);
  EXPECT_THROW(parse_replace_sky("some"), UsageError);
}

}  // namespace
}  // namespace probe
