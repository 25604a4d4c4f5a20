// Absolute daylight: IES RP-21-1984 daylight availability (extraterrestrial, direct and sky
// illuminance, zenith luminance, the sun:sky ratio), air masses, and the sun disk's size and
// luminance (docs/formulas.md §3, §4, §6, §8). Angles in radians, illuminance in lux.
#pragma once

#include "probe/sky/air_mass.h"
#include "probe/sky/sky_model.h"

#include <optional>
#include <string_view>

namespace probe {

// IES RP-21 solar illuminance constant E_sc (lx) (11 850 fc; gendaylit solar_constant_l).
inline constexpr double kIesSolarIlluminanceLux = 127500.0;

// Extraterrestrial normal illuminance (lx), RP-21 eq. (15): E_sc [1 + 0.034 cos(2π(J − 2)/365)]
// for day of year J (1…366), or E_sc itself (mean Earth–Sun distance) without one.
double extraterrestrial_illuminance_lux(std::optional<int> day_of_year = std::nullopt);

// The three RP-21 sky conditions.
enum class IesSky { kClear, kPartlyCloudy, kOvercast };

struct DaylightOptions {
  std::optional<int> day_of_year;  // Earth–Sun distance for E_xt; mean distance if unset
  AirMassModel air_mass = AirMassModel::kSecant;  // RP-21's own choice
};

// Every function below takes the solar altitude α in radians within [0, π/2] and throws
// UsageError outside it.

// Direct normal illuminance (lx), RP-21 eq. (19): E_xt exp(−c m), c = 0.21 clear, 0.80 partly
// cloudy; 0 for overcast (no direct component).
double ies_direct_normal_lux(IesSky sky, double solar_altitude_rad, const DaylightOptions& options = {});
// Sky (diffuse) horizontal illuminance (lx), RP-21 eq. (22): A + B sin^C α klx; clear 0.8, 15.5,
// 0.5; partly cloudy 0.3, 45.0, 1.0; overcast 0.3, 21.0, 1.0.
double ies_sky_horizontal_lux(IesSky sky, double solar_altitude_rad);
// The RP-21 zenith-luminance ratio table (IES RP-21-1984 eq. (25)) in its own units, foot-lamberts
// per foot-candle, interpolated linearly in α between its 5° nodes; overcast 1.286 (= 9/7).
double ies_zenith_ratio_fl_per_fc(IesSky sky, double solar_altitude_rad);
// Zenith luminance (cd/m²) = E_kh × table / π (the fL/fc → SI conversion, docs/formulas.md
// §3.2).
double ies_zenith_luminance_nits(IesSky sky, double solar_altitude_rad);
// E_dh / E_kh = E_dn sin α / E_kh, the direct-sun : sky horizontal illuminance ratio
// (docs/formulas.md §4).
double ies_sun_sky_ratio(IesSky sky, double solar_altitude_rad, const DaylightOptions& options = {});

// The relative distribution RP-21 pairs with each condition: CIE 1973 clear, IES partly cloudy,
// CIE overcast.
SkySpec ies_sky_spec(IesSky sky);

// The RP-21 condition a sky distribution describes, for absolute scales that follow the sky:
// overcast for CIE S 011 types 1–5, the CIE overcast sky and Perez ε < 1.065 (its overcast
// clearness bin); clear for types 11–15, the CIE 1973 clear sky and Perez ε ≥ 4.5 (its clear
// bins 7–8); partly cloudy for types 6–10, RP-21's own partly cloudy sky, Radiance's
// intermediate sky and the Perez bins between. Custom CIE coefficients say nothing of the
// weather: clear (RP-21's sunny default).
IesSky ies_condition_of(const SkySpec& sky);
std::string_view ies_condition_name(IesSky sky);  // "clear", "partly-cloudy", "overcast"

// All of the above at once.
struct IesDaylight {
  double direct_normal_lux = 0;      // E_dn
  double direct_horizontal_lux = 0;  // E_dh = E_dn sin α
  double sky_horizontal_lux = 0;     // E_kh
  double zenith_luminance_nits = 0;  // from the ratio table
  double sun_sky_ratio() const { return sky_horizontal_lux > 0 ? direct_horizontal_lux / sky_horizontal_lux : 0; }
};
IesDaylight ies_daylight(IesSky sky, double solar_altitude_rad, const DaylightOptions& options = {});

// Radiance gensky +s (CIE 1973 clear sky with sun) as photometric quantities (Radiance
// src/gen/gensky.c; docs/formulas.md §4): the sun is lowered to 87° when higher, as gensky does;
// zenith luminance (1.376 T − 1.81) tan α + 0.38 kcd/m²; sun luminance
// 1.5e9 (1.147 − 0.147 / max(sin α, 0.16)) cd/m² over 6e-5 sr. The sky's horizontal illuminance
// uses our exact E_h/L_z where gensky uses its normsc() fit (±0.2 %, docs/formulas.md §9.3).
// Multiply sun_sky_ratio() by 203/208 for the ratio of the radiometric values gensky writes
// (SKYEFFICACY / SUNEFFICACY).
struct GenskyClearDaylight {
  double solar_altitude_rad = 0;     // after the 87° limit
  double zenith_luminance_nits = 0;
  double sky_horizontal_lux = 0;
  double sun_luminance_nits = 0;
  double direct_normal_lux = 0;      // sun luminance × 6e-5 sr
  double direct_horizontal_lux = 0;
  double sun_sky_ratio() const { return sky_horizontal_lux > 0 ? direct_horizontal_lux / sky_horizontal_lux : 0; }
};
GenskyClearDaylight gensky_clear_daylight(double solar_altitude_rad, double turbidity = 2.45);

// Earth–Sun distance (AU) on a day of year, low-precision almanac series
// 1.00014 − 0.01671 cos g − 0.00014 cos 2g with mean anomaly g = 2π(J − 4)/365.256 (perihelion
// about 3–4 January; the date shifts by a day from year to year, up to 3e-4 AU).
double earth_sun_distance_au(int day_of_year);
// Apparent angular diameter of the sun (radians) at a distance (AU): 2 asin(R☉ / r), IAU 2015
// nominal R☉ = 695 700 km; 0.5329° at 1 AU.
double sun_angular_diameter_rad(double distance_au = 1.0);
// Solid angle (sr) of a disk of angular radius r: 2π(1 − cos r); 6.794e-5 sr for the mean sun.
double disk_solid_angle_sr(double angular_radius_rad);
// Luminance (cd/m²) of a uniform disk of angular radius r (radians) that gives normal
// illuminance E_dn (lx): E_dn / (π sin² r), exact for a uniform disk (E = L ∫ cos θ dΩ), which is
// E_dn/Ω to within r²/4 (5e-6 for the sun). No limb darkening: the disk is modelled as uniform.
double sun_disk_luminance_nits(double direct_normal_lux, double angular_radius_rad);

}  // namespace probe
