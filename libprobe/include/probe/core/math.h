// The numeric primitives every layer shares: π, degrees ↔ radians, and the wrapping of angles
// in degrees. Each is defined here once, so every file computes the same double.
// Frames and azimuth conventions: docs/conventions.md.
#pragma once

#include <cmath>

namespace probe {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;  // one degree in radians: angle_deg * kDeg
inline constexpr double kRad = 180.0 / kPi;  // one radian in degrees: angle_rad * kRad

// Degrees to radians and back (the factors above, exactly).
inline double deg_to_rad(double deg) { return deg * kDeg; }
inline double rad_to_deg(double rad) { return rad * kRad; }

// An angle in degrees wrapped to [0, 360); exact (fmod is).
inline double wrap_deg_360(double deg) {
  const double r = std::fmod(deg, 360.0);
  return r < 0.0 ? r + 360.0 : r;
}

// An angle in degrees wrapped to (−180, 180]; exact (remainder is).
inline double wrap_deg_180(double deg) {
  const double r = std::remainder(deg, 360.0);
  return r <= -180.0 ? r + 360.0 : r;
}

// The compass azimuth (degrees clockwise from true north, in [0, 360)) of a map azimuth in
// (−180°, 180°] on a probe whose centre column faces compass azimuth orientation_deg in
// [0, 360): compass = map + orientation (docs/conventions.md).
inline double compass_azimuth_deg(double map_azimuth_deg, double orientation_deg) {
  return std::fmod(map_azimuth_deg + orientation_deg + 720.0, 360.0);
}

}  // namespace probe
