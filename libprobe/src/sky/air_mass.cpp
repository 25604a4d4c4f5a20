// Relative optical air mass (air_mass.h).
#include "probe/sky/air_mass.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include "sky/solar_altitude.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace probe {

void check_solar_altitude(double alpha) {
  if (!(alpha >= 0.0 && alpha <= kPi / 2 + 1e-12)) {
    throw UsageError("daylight: the solar altitude must be within 0-90 deg, got " +
                     std::to_string(alpha / kDeg) + " deg");
  }
}

double relative_air_mass(double solar_altitude_rad, AirMassModel model) {
  check_solar_altitude(solar_altitude_rad);
  const double alpha = std::min(solar_altitude_rad, kPi / 2);
  const double zenith_deg = 90.0 - alpha / kDeg;
  switch (model) {
    case AirMassModel::kSecant: return 1.0 / std::sin(alpha);
    case AirMassModel::kKastenYoung1989:
      // Source: Kasten & Young 1989, Applied Optics 28:4735, eq. 3 (pvlib's 'kastenyoung1989').
      return 1.0 / (std::cos(zenith_deg * kDeg) + 0.50572 * std::pow(96.07995 - zenith_deg, -1.6364));
    case AirMassModel::kKasten1966:
      // Source: Kasten 1966, Arch. Met. Geoph. Biokl. B 14:206 (Radiance gendaylit.c air_mass(),
      // gendaymtx.c CalcAirMass).
      return 1.0 / (std::cos(zenith_deg * kDeg) + 0.15 * std::pow(93.885 - zenith_deg, -1.253));
  }
  return 0;
}

}  // namespace probe
