// Relative optical air mass: how much more atmosphere the sun's light crosses at a solar
// altitude than from the zenith (RP-21's secant, Kasten & Young 1989, Kasten 1966).
#pragma once

namespace probe {

enum class AirMassModel {
  kSecant,           // m = 1 / sin α, RP-21 eq. (16)
  kKastenYoung1989,  // m = 1 / [cos Z + 0.50572 (96.07995° − Z)^−1.6364], Z apparent, degrees
  kKasten1966,       // m = 1 / [cos Z + 0.15 (93.885° − Z)^−1.253] (gendaylit, Perez)
};

// Relative optical air mass at solar altitude α (radians, 0…π/2). The secant is infinite at
// α = 0; the Kasten forms stay finite there (37.92 and 36.51).
double relative_air_mass(double solar_altitude_rad, AirMassModel model);

}  // namespace probe
