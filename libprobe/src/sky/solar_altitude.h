// Private to libprobe: the range check of a solar altitude shared by the air masses and the
// daylight formulas, so both reject a bad altitude with the same message.
#pragma once

namespace probe {

// Throws UsageError unless 0 ≤ alpha ≤ π/2 (radians; π/2 + 1e-12 is let through as rounding).
void check_solar_altitude(double alpha);

}  // namespace probe
