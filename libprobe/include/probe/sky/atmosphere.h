// The standard atmosphere's air pressure at an elevation: what refraction is computed with when a
// site's pressure is not known (ISO 2533:1975 = U.S. Standard Atmosphere 1976 below 20 km).
#pragma once

namespace probe {

// Pressure (hPa) of the ISO 2533 standard atmosphere at geometric elevation_m (metres above mean
// sea level, [-1000, 100000] like probe::Site): the troposphere (288.15 K at sea level, lapse
// 6.5 K/km) to 11 km geopotential, then the isothermal layer (216.65 K) to 20 km; higher sites get
// the 20 km pressure (55.3 hPa: refraction there is an eighteenth of sea level's). 1013.25 at 0 m,
// 898.76 at 1000 m, 540.48 at 5000 m. Throws probe::UsageError for a NaN or out-of-range input.
double standard_pressure_hpa(double elevation_m);

}  // namespace probe
