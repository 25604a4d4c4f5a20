// The NREL SPA against independent numbers: the publication's worked example step by step, 200
// reference positions computed with pvlib's SPA and with ERFA (sun_cases.tsv), measured ΔT from
// the IERS, the inverse problems as round trips, and the input checks.
#include "capture/spa_steps.h"  // private header: each SPA step, for the worked example

#include "probe/core/error.h"
#include "probe/capture/solar_position.h"
#include "probe/core/math.h"
#include "reference_tsv.h"
#include "utc_at.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace {

using probe::Site;
using probe::SolarPosition;
using probe::TimeScales;
using probe::UtcInstant;
using probe::deg_to_rad;
using probe::kPi;

using probe::testing::at;

// Great-circle angle (degrees) between two (zenith, azimuth) directions.
double separation_deg(double z1, double a1, double z2, double a2) {
  const double x1 = std::sin(deg_to_rad(z1)) * std::sin(deg_to_rad(a1)), y1 = std::sin(deg_to_rad(z1)) * std::cos(deg_to_rad(a1));
  const double x2 = std::sin(deg_to_rad(z2)) * std::sin(deg_to_rad(a2)), y2 = std::sin(deg_to_rad(z2)) * std::cos(deg_to_rad(a2));
  const double w1 = std::cos(deg_to_rad(z1)), w2 = std::cos(deg_to_rad(z2));
  const double cx = y1 * w2 - w1 * y2, cy = w1 * x2 - x1 * w2, cz = x1 * y2 - y1 * x2;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), x1 * x2 + y1 * y2 + w1 * w2) * 180.0 /
         kPi;
}

double seconds_between(const UtcInstant& a, const UtcInstant& b) {
  return (probe::julian_day(a) - probe::julian_day(b)) * 86400.0;
}

// The worked example of Reda & Andreas (NREL/TP-560-34302, Table A5.1; the same inputs and
// output as the report's spa_tester): 2003-10-17 12:30:30 at UTC−7, 39.742476° N, 105.1786° W,
// 1830.14 m, 820 mbar, 11 °C, ΔT = 67 s, ΔUT1 = 0.
Site golden() {
  Site s;
  s.latitude_deg = 39.742476;
  s.longitude_deg = -105.1786;
  s.elevation_m = 1830.14;
  s.pressure_hpa = 820.0;
  s.temperature_c = 11.0;
  return s;
}
const UtcInstant kExample = at(2003, 10, 17, 19, 30, 30.0);
TimeScales example_scales() {
  TimeScales ts;
  ts.delta_t_s = 67.0;
  ts.dut1_s = 0.0;
  return ts;
}

// Each published digit must be reproduced: the tolerances are half a unit in the last digit
// printed (the rounding of the published value itself).
TEST(SolarPosition, WorkedExampleStepByStep) {
  namespace spa = probe::spa;
  const double jd = probe::julian_day(kExample);
  EXPECT_NEAR(jd, 2452930.312847, 5e-7);
  const spa::Geocentric g = spa::geocentric(jd, 67.0);
  EXPECT_NEAR(g.jde, 2452930.313623, 5e-7);
  // JC and JME as tabulated were computed from the JD rounded to 1e-6 d: that much.
  EXPECT_NEAR(g.jc, 0.0379277986858, 5e-7 / 36525.0);
  EXPECT_NEAR(g.jme, 0.003792781991685, 5e-7 / 365250.0);
  EXPECT_NEAR(g.l, 24.0182616917, 5e-11);
  EXPECT_NEAR(g.b, -0.0001011219, 5e-11);
  EXPECT_NEAR(g.r, 0.9965422974, 5e-11);
  EXPECT_NEAR(g.theta, 204.0182616917, 5e-11);
  EXPECT_NEAR(g.beta, 0.0001011219, 5e-11);
  EXPECT_NEAR(g.args.x[0], 17185.861179, 5e-7);
  EXPECT_NEAR(g.args.x[1], 1722.893218, 5e-7);
  EXPECT_NEAR(g.args.x[2], 18234.075703, 5e-7);
  EXPECT_NEAR(g.args.x[3], 18420.071012, 5e-7);
  EXPECT_NEAR(g.args.x[4], 51.686951, 5e-7);
  EXPECT_NEAR(g.nut.longitude, -0.00399840, 5e-9);
  EXPECT_NEAR(g.nut.obliquity, 0.00166657, 5e-9);
  EXPECT_NEAR(g.eps0_arcsec, 84379.672625, 5e-7);
  EXPECT_NEAR(g.eps, 23.440465, 5e-7);
  EXPECT_NEAR(g.delta_tau, -0.005711, 5e-7);
  EXPECT_NEAR(g.lambda, 204.0085519281, 5e-11);
  // Why 1e-6: ν0 turns 361°/day, so a double JD's resolution (5e-10 d) alone moves it by
  // 2e-7°; the published sixth decimal is at that limit (ν below, 4e-3° later in the chain,
  // matches to its last digit).
  EXPECT_NEAR(g.nu0, 318.515579, 1e-6);
  EXPECT_NEAR(g.nu, 318.511910, 5e-7);
  EXPECT_NEAR(g.alpha, 202.22741, 5e-6);
  EXPECT_NEAR(g.delta, -9.31434, 5e-6);

  const Site site = golden();
  const double h = spa::observer_hour_angle(g.nu, site.longitude_deg, g.alpha);
  EXPECT_NEAR(h, 11.105900, 5e-6);  // H 11.105902 in spa_tester's six decimals
  const double xi = spa::equatorial_horizontal_parallax(g.r);
  EXPECT_NEAR(xi, 0.002451, 5e-7);
  const spa::ObserverTerms obs = spa::observer_terms(site.latitude_deg, site.elevation_m);
  const double d_alpha = spa::parallax_in_right_ascension(obs.x, xi, h, g.delta);
  EXPECT_NEAR(d_alpha, -0.000369, 5e-7);
  EXPECT_NEAR(spa::topocentric_right_ascension(g.alpha, d_alpha), 202.22704, 5e-6);
  const double delta_p = spa::topocentric_declination(g.delta, obs.x, obs.y, xi, d_alpha, h);
  EXPECT_NEAR(delta_p, -9.316179, 5e-7);
  const double h_p = spa::topocentric_hour_angle(h, d_alpha);
  EXPECT_NEAR(h_p, 11.10629, 3e-5);  // tabulated 11.10629; spa_tester's chain gives 11.10627
  const double e0 = spa::topocentric_elevation_no_refraction(site.latitude_deg, delta_p, h_p);
  EXPECT_NEAR(e0, 39.872046, 5e-7);
  const double de = spa::refraction_correction(site.pressure_hpa, site.temperature_c, e0);
  EXPECT_NEAR(de, 0.016332, 5e-7);
  EXPECT_NEAR(e0 + de, 39.888378, 5e-7);
  const double gamma = spa::topocentric_astronomers_azimuth(h_p, delta_p, site.latitude_deg);
  EXPECT_NEAR(gamma, 14.340241, 5e-7);
  EXPECT_NEAR(spa::topocentric_azimuth(gamma), 194.340241, 5e-7);
}

TEST(SolarPosition, WorkedExampleResult) {
  const SolarPosition p = probe::solar_position(kExample, golden(), example_scales());
  // Published: zenith 50.11162°, azimuth 194.34024° (spa_tester: 50.111622, 194.340241).
  EXPECT_NEAR(p.zenith_deg, 50.111622, 5e-7);
  EXPECT_NEAR(p.azimuth_deg, 194.340241, 5e-7);
  EXPECT_NEAR(p.true_zenith_deg, 90.0 - 39.872046, 5e-7);
  EXPECT_EQ(p.true_azimuth_deg, p.azimuth_deg);
  EXPECT_NEAR(p.refraction_deg, 0.016332, 5e-7);
  EXPECT_NEAR(p.declination_deg, -9.316179, 5e-7);
  EXPECT_NEAR(p.earth_sun_distance_au, 0.9965422974, 5e-11);
  // Equation of time 14.64 min, as pvlib's test_spa.py gives for the example (two decimals).
  // It agrees with the published transit: 12:00 − λ/15 − E = 18:46:04 UTC for λ = −105.1786°.
  EXPECT_NEAR(p.equation_of_time_min, 14.64, 0.005);
  EXPECT_NEAR(p.julian_day_ut1, 2452930.312847, 5e-7);
  EXPECT_EQ(p.delta_t_s, 67.0);
  // Angular radius: asin(695700 km / (R · 149597870.7 km)); at 1 AU the diameter is 0.5329°
  // (docs/formulas.md §8), here R < 1 so it is larger by the factor 1/R.
  EXPECT_NEAR(p.angular_radius_deg, 0.5329 / 2 / 0.9965422974, 5e-5);  // 4th digit of 0.5329
}

// A.2 for the example's UTC day. Published, local (UTC−7): sunrise 06:12:43, transit 11:46:04,
// sunset 17:20:19 — A.2's events of the UT day 2003-10-17, so that sunset is 00:20:19 UTC (the
// previous local evening). Printed truncated or rounded to the second: allow 1 s.
// The equation of time's yearly extremes (any almanac): about −14.2 min around February 11 and
// +16.4 min around November 3.
TEST(SolarPosition, EquationOfTimeExtremes) {
  const Site greenwich;
  EXPECT_NEAR(probe::solar_position(at(2024, 2, 11, 12), greenwich).equation_of_time_min, -14.2, 0.1);
  EXPECT_NEAR(probe::solar_position(at(2024, 11, 3, 12), greenwich).equation_of_time_min, 16.4, 0.1);
}

TEST(SolarPosition, WorkedExampleSunriseTransitSunset) {
  const probe::SunDay d = probe::sun_day(kExample, golden(), example_scales());
  ASSERT_TRUE(d.rises);
  ASSERT_TRUE(d.sets);
  EXPECT_NEAR(seconds_between(d.sunrise, at(2003, 10, 17, 13, 12, 43.5)), 0.0, 1.0);
  EXPECT_NEAR(seconds_between(d.transit, at(2003, 10, 17, 18, 46, 4.5)), 0.0, 1.0);
  EXPECT_NEAR(seconds_between(d.sunset, at(2003, 10, 17, 0, 20, 19.5)), 0.0, 1.0);
  // At transit the sun is on the meridian: elevation 90° − (φ − δ′) plus the refraction. δ′ is
  // −9.316179° at 19:30:30 (above) and changes by −0.38°/day, so −9.304° at 18:46; refraction
  // 0.016° as in the example. Why 0.005°: δ′ read to 1e-3° and refraction at 41° vs 40°.
  EXPECT_NEAR(d.transit_elevation_deg, 90.0 - (39.742476 + 9.304) + 0.016, 0.005);
  // The same instants as exact crossings of the A.2 definition (true elevation −0.8333°).
  const auto crossings = probe::times_at_elevation(at(2003, 10, 17), 24.0, golden(), -0.83337,
                                                   false, example_scales());
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_FALSE(crossings[0].rising);
  EXPECT_TRUE(crossings[1].rising);
  // Why 3 s: A.2 interpolates geocentric α, δ and corrects once; the root uses the full
  // topocentric position.
  EXPECT_NEAR(seconds_between(crossings[0].utc, d.sunset), 0.0, 3.0);
  EXPECT_NEAR(seconds_between(crossings[1].utc, d.sunrise), 0.0, 3.0);
}

// USNO sunrise/sunset for Golden (39° N, 105° W) and Beijing (39.917° N, 116.383° E) in 2015,
// quoted to the minute in local standard time (UTC−7, UTC+8), as pvlib's test_spa.py lists them.
TEST(SolarPosition, SunriseSunsetAgreeWithUsno) {
  struct Case {
    double lat, lon, tz;
    int month, rise_h, rise_m, set_h, set_m;
  };
  const Case cases[] = {
      {39.0, -105.0, -7, 1, 7, 19, 16, 49},  {39.0, -105.0, -7, 4, 5, 43, 18, 24},
      {39.0, -105.0, -7, 8, 5, 1, 19, 10},   {39.0, -105.0, -7, 12, 7, 1, 16, 38},
      {39.917, 116.383, 8, 1, 7, 36, 17, 0}, {39.917, 116.383, 8, 4, 5, 58, 18, 39},
      {39.917, 116.383, 8, 8, 5, 13, 19, 28}, {39.917, 116.383, 8, 12, 7, 17, 16, 50},
  };
  for (const Case& c : cases) {
    Site s;
    s.latitude_deg = c.lat;
    s.longitude_deg = c.lon;
    TimeScales ts;
    ts.delta_t_s = 67.6;  // 2015 (IERS)
    // The local day 2015-mm-02 as a search window: local midnight in UTC, 24 h.
    const double jd_local_midnight = probe::julian_day(at(2015, c.month, 2)) - c.tz / 24.0;
    const UtcInstant from = probe::instant_from_julian_day(jd_local_midnight);
    const auto x = probe::times_at_elevation(from, 24.0, s, -0.8333, false, ts);
    ASSERT_EQ(x.size(), 2u) << c.lat << " " << c.month;
    ASSERT_TRUE(x[0].rising);
    const double rise = (probe::julian_day(x[0].utc) - jd_local_midnight) * 1440.0;
    const double set = (probe::julian_day(x[1].utc) - jd_local_midnight) * 1440.0;
    // Why 1 min: USNO rounds to the minute (±0.5) and models refraction at the horizon slightly
    // differently.
    EXPECT_NEAR(rise, c.rise_h * 60 + c.rise_m, 1.0) << c.lat << " month " << c.month;
    EXPECT_NEAR(set, c.set_h * 60 + c.set_m, 1.0) << c.lat << " month " << c.month;
  }
}

UtcInstant parse_utc(const std::string& iso) {
  UtcInstant t;
  EXPECT_EQ(std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%lf", &t.year, &t.month, &t.day, &t.hour,
                        &t.minute, &t.second),
            6)
      << iso;
  return t;
}

// Every case of sun_cases.tsv with the file's ΔT and UT1 − UTC (tests/data/reference/README.md).
TEST(SolarPosition, ReferenceCases) {
  const auto table = probe::testing::read_reference("sun_cases.tsv");
  ASSERT_EQ(table.rows.size(), 200u);
  double max_true_spa = 0.0, max_true_erfa = 0.0, max_apparent = 0.0, max_apparent_any = 0.0;
  int apparent_checked = 0;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const std::string& when = table.text(i, "utc_iso");
    Site s;
    s.latitude_deg = table.number(i, "lat");
    s.longitude_deg = table.number(i, "lon");
    s.elevation_m = table.number(i, "elevation_m");
    s.pressure_hpa = table.number(i, "pressure_hPa");
    s.temperature_c = table.number(i, "temperature_C");
    TimeScales ts;
    ts.delta_t_s = table.number(i, "delta_t_s");
    ts.dut1_s = table.number(i, "dut1_s");
    const SolarPosition p = probe::solar_position(parse_utc(when), s, ts);

    const double sep_spa = separation_deg(p.true_zenith_deg, p.true_azimuth_deg,
                                          table.number(i, "spa_true_zenith_deg"),
                                          table.number(i, "spa_true_azimuth_deg"));
    // Why 0.0003°: SPA's stated accuracy; against pvlib's SPA we expect far less (same algorithm
    // and tables; the file prints 7 decimals).
    EXPECT_LT(sep_spa, 0.0003) << when << " " << table.text(i, "note");
    max_true_spa = std::max(max_true_spa, sep_spa);
    // ERFA (IAU 2006/2000A, epv00) is an independent theory: SPA's ±0.0003° must hold against
    // it too (the file measured pvlib-SPA vs ERFA at ≤ 0.000229°).
    const double sep_erfa = separation_deg(p.true_zenith_deg, p.true_azimuth_deg,
                                           table.number(i, "erfa_true_zenith_deg"),
                                           table.number(i, "erfa_true_azimuth_deg"));
    EXPECT_LT(sep_erfa, 0.0003) << when << " " << table.text(i, "note");
    max_true_erfa = std::max(max_true_erfa, sep_erfa);

    const double sep_app = separation_deg(p.zenith_deg, p.azimuth_deg,
                                          table.number(i, "spa_apparent_zenith_deg"),
                                          table.number(i, "spa_apparent_azimuth_deg"));
    max_apparent_any = std::max(max_apparent_any, sep_app);
    if (90.0 - table.number(i, "spa_apparent_zenith_deg") > 5.0) {
      // Why 0.001° above 5°: refraction grows steeply near the horizon, where a tiny
      // difference in e0 changes Δe; above 5° the same formula must agree to this.
      EXPECT_LT(sep_app, 0.001) << when << " " << table.text(i, "note");
      max_apparent = std::max(max_apparent, sep_app);
      ++apparent_checked;
    }
  }
  EXPECT_GT(apparent_checked, 100);
  std::printf("[ measured ] max true sep vs SPA %.3g deg, vs ERFA %.3g deg; apparent (sun > 5 deg, "
              "%d cases) %.3g deg, apparent all cases %.3g deg\n",
              max_true_spa, max_true_erfa, apparent_checked, max_apparent, max_apparent_any);
  RecordProperty("max_true_sep_spa_deg", std::to_string(max_true_spa));
  RecordProperty("max_true_sep_erfa_deg", std::to_string(max_true_erfa));
  RecordProperty("max_apparent_sep_deg", std::to_string(max_apparent));
}

// The leap-second cases of the file, as a sequence: 23:59:59.5, 23:59:60.5 and 00:00:00.5 are
// one second apart in UT1, so the sun moves by the same angle between them.
TEST(SolarPosition, LeapSecondStepsAreUniform) {
  Site s;
  s.latitude_deg = 35.0;
  s.longitude_deg = 139.7;
  s.elevation_m = 40.0;
  TimeScales before, after;
  before.delta_t_s = after.delta_t_s = 68.5927;
  before.dut1_s = -0.408713;
  after.dut1_s = 0.591287;
  const SolarPosition a = probe::solar_position(at(2016, 12, 31, 23, 59, 59.5), s, before);
  const SolarPosition b = probe::solar_position(at(2016, 12, 31, 23, 59, 60.5), s, before);
  const SolarPosition c = probe::solar_position(at(2017, 1, 1, 0, 0, 0.5), s, after);
  EXPECT_NEAR((b.julian_day_ut1 - a.julian_day_ut1) * 86400.0, 1.0, 1e-4);  // double JD: 40 µs
  EXPECT_NEAR((c.julian_day_ut1 - b.julian_day_ut1) * 86400.0, 1.0, 1e-4);
  const double ab = separation_deg(a.true_zenith_deg, a.azimuth_deg, b.true_zenith_deg, b.azimuth_deg);
  const double bc = separation_deg(b.true_zenith_deg, b.azimuth_deg, c.true_zenith_deg, c.azimuth_deg);
  EXPECT_NEAR(ab, bc, 1e-6);  // the sun's motion over 1 s is ~0.004°; its change in 1 s, 1e-9°
}

TEST(SolarPosition, DatelineSidesAgree) {
  Site east, west;
  east.latitude_deg = west.latitude_deg = -16.5;
  east.longitude_deg = 180.0;
  west.longitude_deg = -180.0;
  const UtcInstant t = at(2023, 1, 1, 23, 30);
  const SolarPosition e = probe::solar_position(t, east), w = probe::solar_position(t, west);
  EXPECT_NEAR(e.zenith_deg, w.zenith_deg, 1e-9);
  EXPECT_NEAR(e.azimuth_deg, w.azimuth_deg, 1e-9);
  const probe::SunDay de = probe::sun_day(t, east), dw = probe::sun_day(t, west);
  EXPECT_NEAR(seconds_between(de.sunrise, dw.sunrise), 0.0, 1e-3);
  EXPECT_NEAR(seconds_between(de.transit, dw.transit), 0.0, 1e-3);
  EXPECT_NEAR(seconds_between(de.sunset, dw.sunset), 0.0, 1e-3);
  // Just either side of the line: 0.0002° of longitude apart, 0.05 s of the sun's hour angle.
  east.longitude_deg = 179.9999;
  west.longitude_deg = -179.9999;
  const probe::SunDay ne = probe::sun_day(t, east), nw = probe::sun_day(t, west);
  EXPECT_NEAR(seconds_between(ne.transit, nw.transit), 0.048, 0.01);
}

// Tromsø (69.65° N): polar day at the June solstice, polar night at the December one. The transit
// elevation is then 90° − φ ± ε (ε = 23.44°), plus refraction (≤ 0.02° at 43°, none below −0.83°).
TEST(SolarPosition, PolarDayAndNight) {
  Site tromso;
  tromso.latitude_deg = 69.65;
  tromso.longitude_deg = 18.96;
  const probe::SunDay summer = probe::sun_day(at(2024, 6, 21), tromso);
  EXPECT_FALSE(summer.rises);
  EXPECT_FALSE(summer.sets);
  EXPECT_NEAR(summer.transit_elevation_deg, 90.0 - 69.65 + 23.44 + 0.02, 0.05);
  const probe::SunDay winter = probe::sun_day(at(2024, 12, 21), tromso);
  EXPECT_FALSE(winter.rises);
  EXPECT_FALSE(winter.sets);
  EXPECT_NEAR(winter.transit_elevation_deg, 90.0 - 69.65 - 23.44, 0.05);
  // Transit at local apparent noon: 12:00 − λ/15 h − EOT (−1.8 min on Jun 21, +1.9 on Dec 21).
  EXPECT_NEAR(seconds_between(summer.transit, at(2024, 6, 21, 12)) / 60.0,
              -18.96 * 4.0 + 1.8, 0.5);
  EXPECT_NEAR(seconds_between(winter.transit, at(2024, 12, 21, 12)) / 60.0,
              -18.96 * 4.0 - 1.9, 0.5);
  // No crossing of the horizon in polar night either.
  EXPECT_TRUE(probe::times_at_elevation(at(2024, 12, 21), 24.0, tromso, 0.0).empty());
  // Equator at the equinox: a 12 h 7 min day (refraction and the sun's radius add ~3.5 min at
  // each end).
  const Site equator;
  const probe::SunDay eq = probe::sun_day(at(2024, 3, 20), equator);
  ASSERT_TRUE(eq.rises && eq.sets);
  EXPECT_NEAR(seconds_between(eq.sunset, eq.sunrise) / 60.0, 12 * 60 + 7, 1.0);
}

// Inverse: the sun's elevation at a random instant, searched for in a window around it, must
// give back the instant; and the orientation from a map azimuth.
TEST(SolarPosition, TimesAtElevationRecoverInstants) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  double worst_s = 0.0, worst_orientation = 0.0;
  for (int i = 0; i < 400; ++i) {
    Site s;
    s.latitude_deg = std::asin(2.0 * u(rng) - 1.0) * 180.0 / kPi;  // uniform in area
    s.longitude_deg = 360.0 * u(rng) - 180.0;
    s.elevation_m = 3000.0 * u(rng);
    s.pressure_hpa = 1013.25 * std::exp(-s.elevation_m / 8434.0);
    s.temperature_c = 40.0 * u(rng) - 10.0;
    const UtcInstant t = at(1950 + static_cast<int>(150 * u(rng)), 1 + static_cast<int>(12 * u(rng)),
                            1 + static_cast<int>(28 * u(rng)), static_cast<int>(24 * u(rng)),
                            static_cast<int>(60 * u(rng)), 60.0 * u(rng));
    const bool apparent = i % 2 == 0;
    const SolarPosition p = probe::solar_position(t, s);
    const double elevation = 90.0 - (apparent ? p.zenith_deg : p.true_zenith_deg);
    if (elevation < 5.0) continue;
    // Not within 30 min of transit: there the elevation is flat and the instant ill-defined.
    if (std::abs(p.hour_angle_deg) < 7.5) continue;
    // A window of 3 h around t, not aligned with t (a grid point on the root would make the
    // test easier than real use).
    const UtcInstant from =
        probe::instant_from_julian_day(probe::julian_day(t) - (1.0 + u(rng)) / 24.0);
    const auto x = probe::times_at_elevation(from, 3.0, s, elevation, apparent);
    double best = 1e9;
    const probe::ElevationCrossing* hit = nullptr;
    for (const auto& c : x) {
      const double d = std::abs(seconds_between(c.utc, t));
      if (d < best) best = d, hit = &c;
    }
    ASSERT_NE(hit, nullptr) << probe::format_iso8601(t) << " " << s.latitude_deg;
    // Why 1 s: the brief's acceptance; the solver itself stops at 1e-3 s.
    EXPECT_LT(best, 1.0) << probe::format_iso8601(t) << " lat " << s.latitude_deg;
    EXPECT_EQ(hit->rising, p.hour_angle_deg < 0.0);
    EXPECT_NEAR(hit->azimuth_deg, p.azimuth_deg, 0.01);  // within 1 s the sun moves < 0.005°
    worst_s = std::max(worst_s, best);

    const double orientation = 360.0 * u(rng) - 180.0;
    double map_azimuth = std::fmod(p.azimuth_deg - orientation + 540.0, 360.0) - 180.0;
    const double o = probe::orientation_from_sun(map_azimuth, p.azimuth_deg);
    EXPECT_GT(o, -180.0);
    EXPECT_LE(o, 180.0);
    const double d_o = std::abs(std::remainder(o - orientation, 360.0));
    EXPECT_LT(d_o, 0.001);
    worst_orientation = std::max(worst_orientation, d_o);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  std::printf("[ measured ] times_at_elevation: %d cases, worst %.3g s; orientation worst %.3g deg\n",
              checked, worst_s, worst_orientation);
}

TEST(SolarPosition, TimesAtElevationNearTransitAndEdges) {
  // A target just below the day's maximum: two crossings a few minutes either side of transit,
  // within one grid step of each other (found from the extremum, not from a sign change).
  const Site site = golden();
  const TimeScales ts = example_scales();
  const probe::SunDay d = probe::sun_day(kExample, site, ts);
  const double max_elevation = d.transit_elevation_deg;
  const auto x = probe::times_at_elevation(at(2003, 10, 17, 12), 12.0, site, max_elevation - 0.001,
                                           true, ts);
  ASSERT_EQ(x.size(), 2u);
  EXPECT_TRUE(x[0].rising);
  EXPECT_FALSE(x[1].rising);
  EXPECT_LT(seconds_between(x[0].utc, d.transit), 0.0);
  EXPECT_GT(seconds_between(x[1].utc, d.transit), 0.0);
  EXPECT_LT(seconds_between(x[1].utc, x[0].utc), 600.0);
  // Above the maximum: none.
  EXPECT_TRUE(probe::times_at_elevation(at(2003, 10, 17, 12), 12.0, site, max_elevation + 0.01,
                                        true, ts)
                  .empty());
  // The apparent elevation never takes values in SPA's refraction step just below the horizon.
  EXPECT_TRUE(probe::times_at_elevation(at(2003, 10, 17), 24.0, site, -0.5, true, ts).empty());
  // Several days: two crossings a day, alternating, sorted.
  const auto week = probe::times_at_elevation(at(2003, 10, 17), 7 * 24.0, site, 10.0, true, ts);
  ASSERT_EQ(week.size(), 14u);
  for (std::size_t i = 1; i < week.size(); ++i) {
    EXPECT_GT(seconds_between(week[i].utc, week[i - 1].utc), 3600.0);
    EXPECT_NE(week[i].rising, week[i - 1].rising);
  }
}

// ΔT model against ΔT measured by the IERS (the IERS-B rows of sun_cases.tsv, 1962–2024), and
// the Espenak–Meeus construction: the branches join (their largest step is 0.25 s at 1600) and
// the value 17203.7 s they fixed at −500.
TEST(SolarPosition, DeltaTModel) {
  const auto table = probe::testing::read_reference("sun_cases.tsv");
  int measured = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    if (table.text(i, "dut1_source") != "IERS-B") continue;
    const UtcInstant t = parse_utc(table.text(i, "utc_iso"));
    const double y = t.year + (t.month - 0.5) / 12.0;
    const double d = std::abs(probe::delta_t_model(y) - table.number(i, "delta_t_s"));
    // Why 7 s after 2005: that branch was an extrapolation made in 2006 and runs up to 6 s high
    // by 2024 (the Earth's rotation sped up); before 2005 the fits follow the measurements
    // within 1 s. What ΔT costs: only the ephemeris time moves (UT1 comes from UTC + ΔUT1), and
    // the sun's longitude changes 1.1e-5°/s, so 6 s of ΔT error is 7e-5° of position.
    EXPECT_LT(d, t.year < 2005 ? 1.0 : 7.0) << table.text(i, "utc_iso");
    worst = std::max(worst, d);
    ++measured;
  }
  EXPECT_GT(measured, 80);  // the file has 91 IERS-B rows
  std::printf("[ measured ] delta_t_model vs IERS: %d cases, worst %.3g s\n", measured, worst);
  EXPECT_NEAR(probe::delta_t_model(-500.0), 17203.7, 0.1);
  for (double y : {-500.0, 500.0, 1600.0, 1700.0, 1800.0, 1860.0, 1900.0, 1920.0, 1941.0, 1961.0,
                   1986.0, 2005.0, 2050.0, 2150.0}) {
    EXPECT_NEAR(probe::delta_t_model(y - 1e-9), probe::delta_t_model(y), 0.26) << y;
  }
  EXPECT_THROW(probe::delta_t_model(std::nan("")), probe::UsageError);
  // The default time scales use the model.
  Site s;
  const SolarPosition p = probe::solar_position(at(2003, 10, 17, 19, 30, 30.0), s);
  EXPECT_NEAR(p.delta_t_s, probe::delta_t_model(2003.0 + 290.0 / 365.0), 0.01);
}

TEST(SolarPosition, RejectsBadInput) {
  const UtcInstant t = at(2024, 6, 1, 12);
  auto bad_site = [&](auto change) {
    Site s;
    change(s);
    EXPECT_THROW(probe::solar_position(t, s), probe::UsageError);
    EXPECT_THROW(probe::sun_day(t, s), probe::UsageError);
    EXPECT_THROW(probe::times_at_elevation(t, 24, s, 10), probe::UsageError);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bad_site([](Site& s) { s.latitude_deg = 90.0001; });
  bad_site([](Site& s) { s.latitude_deg = -91; });
  bad_site([&](Site& s) { s.latitude_deg = nan; });
  bad_site([](Site& s) { s.longitude_deg = 180.5; });
  bad_site([&](Site& s) { s.longitude_deg = nan; });
  bad_site([&](Site& s) { s.elevation_m = nan; });
  bad_site([](Site& s) { s.elevation_m = -5000; });
  bad_site([](Site& s) { s.pressure_hpa = 0; });
  bad_site([](Site& s) { s.pressure_hpa = -3; });
  bad_site([](Site& s) { s.pressure_hpa = 101325; });  // Pa, not hPa
  bad_site([&](Site& s) { s.pressure_hpa = nan; });
  bad_site([](Site& s) { s.temperature_c = -300; });
  bad_site([](Site& s) { s.temperature_c = 288.15; });  // K, not °C
  bad_site([&](Site& s) { s.temperature_c = nan; });

  const Site ok;
  EXPECT_NO_THROW(probe::solar_position(at(2024, 6, 1, 12), ok));
  EXPECT_NO_THROW(probe::solar_position(at(-2000, 1, 1), ok));
  EXPECT_NO_THROW(probe::solar_position(at(1972, 6, 30, 23, 59, 60.0), ok));
  EXPECT_THROW(probe::solar_position(at(-2001, 1, 1), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(6001, 1, 1), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 13, 1), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 2, 30), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 1, 1, 24), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 1, 1, 0, 60), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 1, 1, 0, 0, 61.0), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 1, 1, 12, 0, 60.5), ok), probe::UsageError);
  EXPECT_THROW(probe::solar_position(at(2024, 1, 1, 0, 0, nan), ok), probe::UsageError);

  TimeScales ts;
  ts.delta_t_s = std::numeric_limits<double>::infinity();
  EXPECT_THROW(probe::solar_position(t, ok, ts), probe::UsageError);
  ts.delta_t_s = 69.0;
  ts.dut1_s = 1.5;
  EXPECT_THROW(probe::solar_position(t, ok, ts), probe::UsageError);
  ts.dut1_s = nan;
  EXPECT_THROW(probe::solar_position(t, ok, ts), probe::UsageError);

  EXPECT_THROW(probe::times_at_elevation(t, 0.0, ok, 10), probe::UsageError);
  EXPECT_THROW(probe::times_at_elevation(t, nan, ok, 10), probe::UsageError);
  EXPECT_THROW(probe::times_at_elevation(t, 1e6, ok, 10), probe::UsageError);
  EXPECT_THROW(probe::times_at_elevation(t, 24, ok, 91), probe::UsageError);
  EXPECT_THROW(probe::times_at_elevation(t, 24, ok, nan), probe::UsageError);
  EXPECT_THROW(probe::sun_day(t, ok, {}, nan), probe::UsageError);
  EXPECT_THROW(probe::orientation_from_sun(nan, 10.0), probe::UsageError);
  EXPECT_THROW(probe::orientation_from_sun(10.0, std::numeric_limits<double>::infinity()),
               probe::UsageError);
  // The message names the field.
  try {
    Site s;
    s.latitude_deg = 95;
    probe::solar_position(t, s);
    FAIL();
  } catch (const probe::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("latitude"), std::string::npos) << e.what();
  }
}

TEST(SolarPosition, OrientationWrapsToHalfOpenCircle) {
  EXPECT_DOUBLE_EQ(probe::orientation_from_sun(10.0, 40.0), 30.0);
  EXPECT_DOUBLE_EQ(probe::orientation_from_sun(170.0, -170.0), 20.0);
  EXPECT_DOUBLE_EQ(probe::orientation_from_sun(0.0, 180.0), 180.0);
  EXPECT_DOUBLE_EQ(probe::orientation_from_sun(180.0, 0.0), 180.0);  // −180 → 180
  EXPECT_DOUBLE_EQ(probe::orientation_from_sun(-90.0, 350.0), 80.0);
}

}  // namespace
