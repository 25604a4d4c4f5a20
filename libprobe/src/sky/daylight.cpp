// IES RP-21 daylight availability, air masses and the sun disk (IES RP-21-1984;
// Kasten & Young 1989; IAU 2015 Resolution B3; docs/formulas.md §3, §6, §8).
#include "probe/sky/daylight.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include "sky/solar_altitude.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace probe {

namespace {

// Source: IAU 2015 Resolution B3 nominal solar radius; IAU 2012 astronomical unit.
constexpr double kSunRadiusKm = 695700.0;
constexpr double kAstronomicalUnitKm = 149597870.7;

// RP-21 zenith-luminance ratio L_z/E_kh in fL/fc, α = 90°, 85°, …, 0° (IES RP-21-1984
// eq. (25)'s tables, as ported in Rogreis/DLN FatLumCC / FatLumPE; π / table equals the integral
// of the matching distribution to 0.2 %, docs/formulas.md §3.2, which our tests check again).
constexpr std::array<double, 19> kClearZenithRatio = {
    3.248, 2.591, 2.086, 1.698, 1.398, 1.165, 0.985, 0.844, 0.734, 0.648,
    0.581, 0.530, 0.491, 0.464, 0.446, 0.436, 0.435, 0.440, 0.452};
constexpr std::array<double, 19> kPartlyCloudyZenithRatio = {
    2.002, 1.782, 1.595, 1.434, 1.296, 1.178, 1.076, 0.990, 0.916, 0.854,
    0.802, 0.758, 0.723, 0.694, 0.672, 0.656, 0.644, 0.636, 0.632};
constexpr double kOvercastZenithRatio = 1.286;

struct SkyConstants {
  double extinction;  // c of eq. (19); 0 marks "no direct component"
  double a_klx, b_klx, c;  // E_kh = A + B sin^C α, eq. (22)
};

// Source: RP-21 eqs. (19) and (22) as Rogreis/DLN Calculos.cs and radiance-general, Oct 2003.
SkyConstants constants(IesSky sky) {
  switch (sky) {
    case IesSky::kClear: return {0.21, 0.8, 15.5, 0.5};
    case IesSky::kPartlyCloudy: return {0.80, 0.3, 45.0, 1.0};
    case IesSky::kOvercast: return {0.0, 0.3, 21.0, 1.0};
  }
  return {};
}

}  // namespace

double extraterrestrial_illuminance_lux(std::optional<int> day_of_year) {
  if (!day_of_year) return kIesSolarIlluminanceLux;
  return kIesSolarIlluminanceLux * (1.0 + 0.034 * std::cos(2.0 * kPi * (*day_of_year - 2) / 365.0));
}

double ies_direct_normal_lux(IesSky sky, double solar_altitude_rad, const DaylightOptions& options) {
  const SkyConstants k = constants(sky);
  const double m = relative_air_mass(solar_altitude_rad, options.air_mass);
  if (k.extinction == 0.0 || std::isinf(m)) return 0.0;
  return extraterrestrial_illuminance_lux(options.day_of_year) * std::exp(-k.extinction * m);
}

double ies_sky_horizontal_lux(IesSky sky, double solar_altitude_rad) {
  check_solar_altitude(solar_altitude_rad);
  const SkyConstants k = constants(sky);
  const double s = std::sin(std::min(solar_altitude_rad, kPi / 2));
  return 1000.0 * (k.a_klx + k.b_klx * std::pow(s, k.c));
}

double ies_zenith_ratio_fl_per_fc(IesSky sky, double solar_altitude_rad) {
  check_solar_altitude(solar_altitude_rad);
  if (sky == IesSky::kOvercast) return kOvercastZenithRatio;
  const auto& table = sky == IesSky::kClear ? kClearZenithRatio : kPartlyCloudyZenithRatio;
  // Index 0 is 90°, index 18 is 0°.
  const double pos = std::clamp((90.0 - solar_altitude_rad / kDeg) / 5.0, 0.0, 18.0);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(pos), 17);
  const double t = pos - static_cast<double>(i);
  return table[i] + t * (table[i + 1] - table[i]);
}

double ies_zenith_luminance_nits(IesSky sky, double solar_altitude_rad) {
  // Why: the table is in fL/fc; 1 fL = (1/π) cd/ft², so L_z [cd/m²] = E_kh [lx] × table / π
  // (docs/formulas.md §3.2).
  return ies_sky_horizontal_lux(sky, solar_altitude_rad) *
         ies_zenith_ratio_fl_per_fc(sky, solar_altitude_rad) / kPi;
}

double ies_sun_sky_ratio(IesSky sky, double solar_altitude_rad, const DaylightOptions& options) {
  return ies_daylight(sky, solar_altitude_rad, options).sun_sky_ratio();
}

SkySpec ies_sky_spec(IesSky sky) {
  switch (sky) {
    case IesSky::kClear: return SkySpec::simple(SkyKind::kCie1973Clear);
    case IesSky::kPartlyCloudy: return SkySpec::simple(SkyKind::kIesPartlyCloudy);
    case IesSky::kOvercast: return SkySpec::simple(SkyKind::kCieOvercast);
  }
  return {};
}

IesDaylight ies_daylight(IesSky sky, double solar_altitude_rad, const DaylightOptions& options) {
  IesDaylight d;
  d.direct_normal_lux = ies_direct_normal_lux(sky, solar_altitude_rad, options);
  d.direct_horizontal_lux = d.direct_normal_lux * std::sin(std::min(solar_altitude_rad, kPi / 2));
  d.sky_horizontal_lux = ies_sky_horizontal_lux(sky, solar_altitude_rad);
  d.zenith_luminance_nits = ies_zenith_luminance_nits(sky, solar_altitude_rad);
  return d;
}

GenskyClearDaylight gensky_clear_daylight(double solar_altitude_rad, double turbidity) {
  check_solar_altitude(solar_altitude_rad);
  GenskyClearDaylight g;
  // Source: gensky.c computesky(): "sun too close to zenith, reducing altitude to 87 degrees".
  g.solar_altitude_rad = std::min(solar_altitude_rad, 87.0 * kDeg);
  const double alpha = g.solar_altitude_rad, sin_a = std::sin(alpha);
  g.zenith_luminance_nits = 1000.0 * std::max(0.0, (1.376 * turbidity - 1.81) * std::tan(alpha) + 0.38);
  const SkyModel sky(SkySpec::simple(SkyKind::kCie1973Clear), sky_direction(alpha, 0.0));
  g.sky_horizontal_lux = sky.horizontal_for_zenith(g.zenith_luminance_nits);
  g.sun_luminance_nits = 1.5e9 * (1.147 - 0.147 / std::max(sin_a, 0.16));
  g.direct_normal_lux = g.sun_luminance_nits * 6e-5;
  g.direct_horizontal_lux = g.direct_normal_lux * sin_a;
  return g;
}

double earth_sun_distance_au(int day_of_year) {
  // Source: Astronomical Almanac low-precision solar coordinates, R = 1.00014 − 0.01671 cos g
  // − 0.00014 cos 2g, with g = 357.528° + 0.9856003° n, n = days from J2000.0 (g = 0 near J = 4).
  const double g = 2.0 * kPi * (day_of_year - 4.0) / 365.256;
  return 1.00014 - 0.01671 * std::cos(g) - 0.00014 * std::cos(2.0 * g);
}

double sun_angular_diameter_rad(double distance_au) {
  if (!(distance_au > kSunRadiusKm / kAstronomicalUnitKm)) {
    throw UsageError("sun distance must be positive and outside the sun");
  }
  return 2.0 * std::asin(kSunRadiusKm / (distance_au * kAstronomicalUnitKm));
}

double disk_solid_angle_sr(double angular_radius_rad) {
  // 2π(1 − cos r) in the cancellation-free form 4π sin²(r/2).
  const double s = std::sin(0.5 * angular_radius_rad);
  return 4.0 * kPi * s * s;
}

double sun_disk_luminance_nits(double direct_normal_lux, double angular_radius_rad) {
  if (!(angular_radius_rad > 0 && angular_radius_rad < kPi / 2)) {
    throw UsageError("sun angular radius must be within (0 deg, 90 deg)");
  }
  const double s = std::sin(angular_radius_rad);
  return direct_normal_lux / (kPi * s * s);
}

IesSky ies_condition_of(const SkySpec& sky) {
  switch (sky.kind) {
    case SkyKind::kCieGeneral:
      // CIE S 011/E:2003 Table 1: types 1–5 overcast, 6–10 partly cloudy, 11–15 clear.
      if (sky.cie_type == 0) return IesSky::kClear;
      return sky.cie_type <= 5 ? IesSky::kOvercast : sky.cie_type <= 10 ? IesSky::kPartlyCloudy : IesSky::kClear;
    case SkyKind::kCie1973Clear: return IesSky::kClear;
    case SkyKind::kCieOvercast: return IesSky::kOvercast;
    case SkyKind::kIesPartlyCloudy:
    case SkyKind::kRadianceIntermediate: return IesSky::kPartlyCloudy;
    case SkyKind::kPerez:
      // Perez, Ineichen, Seals, Michalsky & Stewart 1990, Table 1: the clearness bins.
      return sky.perez_epsilon < 1.065 ? IesSky::kOvercast
             : sky.perez_epsilon >= 4.5 ? IesSky::kClear
                                        : IesSky::kPartlyCloudy;
  }
  return IesSky::kClear;
}

std::string_view ies_condition_name(IesSky sky) {
  return sky == IesSky::kClear ? "clear" : sky == IesSky::kPartlyCloudy ? "partly-cloudy" : "overcast";
}

}  // namespace probe
