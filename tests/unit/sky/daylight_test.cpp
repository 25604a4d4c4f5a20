#include "probe/sky/daylight.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "reference_tsv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace probe {
namespace {

TEST(Daylight, SunSkyRatioTableReproduced) {
  const testing::ReferenceTable t = testing::read_reference("sun_sky_ratio.tsv");
  ASSERT_EQ(t.rows.size(), 14u);
  DaylightOptions ky;
  ky.air_mass = AirMassModel::kKastenYoung1989;
  DaylightOptions j172, j355;
  j172.day_of_year = 172;
  j355.day_of_year = 355;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double alpha = t.number(r, "alt_deg") * kDeg;
    const IesDaylight d = ies_daylight(IesSky::kClear, alpha);
    const std::pair<const char*, double> cells[] = {
        {"IES_Edn_klx", d.direct_normal_lux / 1000},
        {"IES_Edh_klx", d.direct_horizontal_lux / 1000},
        {"IES_Ekh_klx", d.sky_horizontal_lux / 1000},
        {"IES_ratio", d.sun_sky_ratio()},
        {"IES_ratio_KY", ies_sun_sky_ratio(IesSky::kClear, alpha, ky)},
        {"IES_ratio_J172", ies_sun_sky_ratio(IesSky::kClear, alpha, j172)},
        {"IES_ratio_J355", ies_sun_sky_ratio(IesSky::kClear, alpha, j355)},
        {"IES_pc_ratio", ies_sun_sky_ratio(IesSky::kPartlyCloudy, alpha)},
    };
    for (const auto& [column, got] : cells) {
      // The table has 4 decimals: we must agree to half a unit in the last (plus rounding).
      EXPECT_NEAR(got, t.number(r, column), testing::half_last_digit(t.text(r, column)) + 1e-12)
          << column << " at " << t.text(r, "alt_deg") << "°";
    }
  }
}

TEST(Daylight, GenskyRatioColumnReproduced) {
  // gensky_ratio is radiometric (sun / 208, sky / 203 lm/W) and uses gensky's normsc() fit for
  // the sky, which is within ±0.21 % of the exact integral we use (docs/formulas.md §9.3), so
  // 0.25 %; the 90° row is gensky's 87°.
  const testing::ReferenceTable t = testing::read_reference("sun_sky_ratio.tsv");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double alpha = t.number(r, "alt_deg") * kDeg;
    const double got = gensky_clear_daylight(alpha).sun_sky_ratio() * 203.0 / 208.0;
    EXPECT_NEAR(got / t.number(r, "gensky_ratio"), 1.0, 2.5e-3) << t.text(r, "alt_deg") << "°";
  }
  EXPECT_EQ(gensky_clear_daylight(90 * kDeg).solar_altitude_rad, 87 * kDeg);
}

TEST(Daylight, ZenithTablesReproducedByIntegratingTheDistributions) {
  // IES RP-21-1984 eq. (25): π / table(α) is E_h/L_z of the paired distribution (docs/formulas.md
  // §3.2). 0.3 % is the required accuracy; the table's 3 decimals alone are worth up to 0.12 %
  // (0.0005 / 0.435), and that is the worst we measure (clear sky at 20°).
  for (int alt = 0; alt <= 90; alt += 5) {
    const double alpha = alt * kDeg;
    for (IesSky sky : {IesSky::kClear, IesSky::kPartlyCloudy, IesSky::kOvercast}) {
      const SkyModel m(ies_sky_spec(sky), sky_direction(alpha, 0.7));
      const double from_table = kPi / ies_zenith_ratio_fl_per_fc(sky, alpha);
      EXPECT_NEAR(m.horizontal_factor_sr() / from_table, 1.0, 3e-3) << alt << "° sky " << static_cast<int>(sky);
    }
  }
  // Overcast: 1.286 ≈ 9/7 = π / (7π/9), to the table's 3 decimals.
  EXPECT_NEAR(ies_zenith_ratio_fl_per_fc(IesSky::kOvercast, 0.3), 9.0 / 7.0, 5e-4);
}

TEST(Daylight, ZenithLuminanceUsesSiUnitsAndInterpolates) {
  // docs/formulas.md §3.2: L_z = E_kh × table / π, not E_kh × table (Rogreis/DLN's mistake).
  const double a45 = 45 * kDeg;
  EXPECT_DOUBLE_EQ(ies_zenith_luminance_nits(IesSky::kClear, a45),
                   ies_sky_horizontal_lux(IesSky::kClear, a45) * 0.648 / kPi);
  EXPECT_DOUBLE_EQ(ies_zenith_ratio_fl_per_fc(IesSky::kClear, 90 * kDeg), 3.248);
  EXPECT_DOUBLE_EQ(ies_zenith_ratio_fl_per_fc(IesSky::kPartlyCloudy, 0.0), 0.632);
  EXPECT_NEAR(ies_zenith_ratio_fl_per_fc(IesSky::kClear, 42.5 * kDeg), (0.581 + 0.648) / 2, 1e-12);
  // The zenith luminance scales the model to about the IES sky illuminance (within the 0.3 %).
  const SkyModel m(ies_sky_spec(IesSky::kClear), sky_direction(a45, 0));
  EXPECT_NEAR(m.horizontal_for_zenith(ies_zenith_luminance_nits(IesSky::kClear, a45)) /
                  ies_sky_horizontal_lux(IesSky::kClear, a45), 1.0, 3e-3);
}

TEST(Daylight, RuleOfThumbAltitudesOfSection5) {
  // docs/formulas.md §4: IES clear E_dh/E_kh = 3 at 24.9°, 4 at 34.5°, 5 at 47.3° (quoted to 0.1°).
  auto altitude_for = [](double ratio) {
    double lo = 1 * kDeg, hi = 89 * kDeg;  // the ratio rises monotonically here
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (ies_sun_sky_ratio(IesSky::kClear, mid) < ratio ? lo : hi) = mid;
    }
    return lo / kDeg;
  };
  EXPECT_NEAR(altitude_for(3.0), 24.9, 0.05);
  EXPECT_NEAR(altitude_for(4.0), 34.5, 0.05);
  EXPECT_NEAR(altitude_for(5.0), 47.3, 0.05);
  EXPECT_EQ(ies_sun_sky_ratio(IesSky::kOvercast, 40 * kDeg), 0.0);  // no direct sun
}

TEST(Daylight, ExtraterrestrialIlluminance) {
  // RP-21 eq. (15): extremes 127.5 × (1 ± 0.034) klx at J = 2 and J = 2 + 365/2.
  EXPECT_DOUBLE_EQ(extraterrestrial_illuminance_lux(), 127500.0);
  EXPECT_NEAR(extraterrestrial_illuminance_lux(2), 127500.0 * 1.034, 1e-9);
  EXPECT_NEAR(extraterrestrial_illuminance_lux(184), 127500.0 * 0.966, 5.0);  // ½ day off the minimum
  EXPECT_EQ(ies_direct_normal_lux(IesSky::kClear, 0.0), 0.0);
  EXPECT_THROW(ies_sky_horizontal_lux(IesSky::kClear, 1.6), UsageError);
}

TEST(Daylight, SunDiskSizeAndLuminance) {
  // docs/formulas.md §8: 0.5329° at 1 AU, 0.5241° at aphelion (1.01671 AU), 0.5420° at perihelion
  // (0.98329 AU); values quoted to 4 decimals of a degree.
  EXPECT_NEAR(sun_angular_diameter_rad(1.0) / kDeg, 0.5329, 5e-5);
  EXPECT_NEAR(sun_angular_diameter_rad(1.01671) / kDeg, 0.5241, 5e-5);
  EXPECT_NEAR(sun_angular_diameter_rad(0.98329) / kDeg, 0.5420, 5e-5);
  // The almanac series' extremes are those distances (to its 5 decimals), near J = 4 and 186.
  EXPECT_NEAR(earth_sun_distance_au(4), 0.98329, 1e-5);
  EXPECT_NEAR(earth_sun_distance_au(187), 1.01671, 1e-5);
  // Ω = 6.794e-5 sr at 1 AU (docs/formulas.md §8, 4 digits).
  const double r = sun_angular_diameter_rad() / 2;
  EXPECT_NEAR(disk_solid_angle_sr(r), 6.794e-5, 5e-9);
  EXPECT_NEAR(disk_solid_angle_sr(0.1), 2 * kPi * (1 - std::cos(0.1)), 1e-15);
  // 110 klx → 1.62e9 cd/m² (docs/formulas.md §8, 3 digits); exactly E / (π sin² r) for a uniform
  // disk.
  EXPECT_NEAR(sun_disk_luminance_nits(110000.0, r), 1.62e9, 0.005e9);
  EXPECT_NEAR(sun_disk_luminance_nits(110000.0, r) * disk_solid_angle_sr(r) / 110000.0, 1.0, 1e-5);
}

TEST(Daylight, IesSkySpecsPairTheDistributions) {
  EXPECT_EQ(ies_sky_spec(IesSky::kClear).name(), "cie-clear");
  EXPECT_EQ(ies_sky_spec(IesSky::kPartlyCloudy).name(), "ies-partly-cloudy");
  EXPECT_EQ(ies_sky_spec(IesSky::kOvercast).name(), "cie-overcast");
}

// CIE S 011 Table 1's groups and Perez 1990's clearness bins, at and around their edges.
TEST(Daylight, TheConditionFollowsTheSkyType) {
  for (int t = 1; t <= 15; ++t)
    EXPECT_EQ(ies_condition_of(SkySpec::cie_standard(t)),
              t <= 5 ? IesSky::kOvercast : t <= 10 ? IesSky::kPartlyCloudy : IesSky::kClear) << t;
  EXPECT_EQ(ies_condition_of(SkySpec::simple(SkyKind::kCieOvercast)), IesSky::kOvercast);
  EXPECT_EQ(ies_condition_of(SkySpec::simple(SkyKind::kCie1973Clear)), IesSky::kClear);
  EXPECT_EQ(ies_condition_of(SkySpec::simple(SkyKind::kIesPartlyCloudy)), IesSky::kPartlyCloudy);
  EXPECT_EQ(ies_condition_of(SkySpec::perez(1.0, 0.2)), IesSky::kOvercast);
  EXPECT_EQ(ies_condition_of(SkySpec::perez(1.065, 0.2)), IesSky::kPartlyCloudy);
  EXPECT_EQ(ies_condition_of(SkySpec::perez(4.49, 0.2)), IesSky::kPartlyCloudy);
  EXPECT_EQ(ies_condition_of(SkySpec::perez(4.5, 0.2)), IesSky::kClear);
  EXPECT_EQ(ies_condition_name(IesSky::kPartlyCloudy), "partly-cloudy");
}

}  // namespace
}  // namespace probe
