// The ISO 2533 standard atmosphere's pressure (atmosphere.h).
#include "probe/sky/atmosphere.h"

#include "probe/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace probe {

double standard_pressure_hpa(double elevation_m) {
  if (!(elevation_m >= -1000.0 && elevation_m <= 100000.0))
  {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", elevation_m);
    throw UsageError(std::string("elevation ") + buf + " m is outside [-1000, 100000] m");
  }
  // ISO 2533 constants: sea-level pressure and temperature, g0, the air's molar mass, the gas
  // constant as the standard states it (8.31432, not CODATA's), the Earth radius for geopotential.
  constexpr double kP0 = 1013.25, kT0 = 288.15, kG0 = 9.80665, kM = 0.0289644, kR = 8.31432;
  constexpr double kEarthRadius = 6356766.0, kLapse = 0.0065, kTropopause = 11000.0, kT11 = 216.65;
  // Why geopotential: the standard's layers are defined in it (H = r z / (r + z)); at 5 km the
  // two altitudes differ by 4 m, 0.2 hPa.
  const double z = std::min(elevation_m, 20000.0);
  const double h = kEarthRadius * z / (kEarthRadius + z);
  const double exponent = kG0 * kM / (kR * kLapse);  // 5.25588
  if (h <= kTropopause) return kP0 * std::pow(kT0 / (kT0 - kLapse * h), -exponent);
  const double p11 = kP0 * std::pow(kT11 / kT0, exponent);
  return p11 * std::exp(-kG0 * kM * (h - kTropopause) / (kR * kT11));
}

}  // namespace probe
