// Perez all-weather sky (Perez, Seals & Michalsky 1993, Solar Energy 50:235; erratum 51:423):
// sky clearness ε and brightness Δ from measured irradiance or illuminance, and the model's
// a…e from (ε, Δ, solar zenith), with Radiance gendaylit's clamps (docs/formulas.md §5).
#pragma once

#include "probe/sky/sky_spec.h"

#include <array>

namespace probe {

inline constexpr int kPerezBins = 8;

// Sky condition as gendaylit prints it: ε ∈ [1, 12], Δ ∈ [0.01, 0.6].
struct PerezCondition {
  double epsilon = 1.0;  // sky clearness (dimensionless)
  double delta = 0.2;    // sky brightness (dimensionless)
};

// Clearness bin 1…8 of ε (edges 1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200; lower edge
// inclusive). ε < 1 counts as bin 1 and ε ≥ 6.2 as bin 8.
int perez_bin(double epsilon);

// The 4 coefficients x1…x4 of each parameter a…e (rows 0…4) of one bin, from gendaylit.c
// coeff_perez[] (Perez et al. 1993 Table 1 as corrected by the erratum).
using PerezBinTable = std::array<std::array<double, 4>, 5>;
const PerezBinTable& perez_bin_table(int bin);

// a…e for a sky condition and a solar zenith angle (radians, 0…π/2): p = x1 + x2 Z + Δ(x3 + x4 Z),
// with bin 1's exceptions for c and d, after gendaylit's clamps (Δ into [0.01, 0.6]; Δ ≥ 0.2 when
// 1.065 < ε < 2.8). Throws UsageError for a zenith outside [0, π/2] or a non-finite ε or Δ.
SkyCoefficients perez_coefficients(double epsilon, double delta, double sun_zenith_rad);

// Earth–Sun eccentricity correction (r₀/r)², the Spencer series gendaylit uses (day 1…366).
double perez_eccentricity(int day_of_year);

// ε and Δ from diffuse horizontal and direct normal irradiance (W/m², diffuse > 0, direct ≥ 0),
// the solar zenith (radians) and the day of year (Perez et al. 1990 eqs. 1–2; Δ uses Kasten's
// 1966 air mass and E₀ = 1367 W/m² × eccentricity). Clamped as gendaylit. Throws UsageError.
PerezCondition perez_condition_from_irradiance(double diffuse_horizontal_w_m2,
                                               double direct_normal_w_m2, double sun_zenith_rad,
                                               int day_of_year);

// The same from illuminances (lx): irradiance = illuminance / efficacy, the efficacies
// depending on ε and Δ, iterated to a fixed point from the start 127.5 klx ≙ 1367 W/m²
// (gendaymtx.c CalcSkyParamFromIllum, which stops after 5 rounds or 10 W/m²; here up to 50
// rounds, to 1e-9 relative). precipitable_water_cm: gendaylit's default 2 cm.
PerezCondition perez_condition_from_illuminance(double diffuse_horizontal_lux,
                                                double direct_normal_lux, double sun_zenith_rad,
                                                int day_of_year,
                                                double precipitable_water_cm = 2.0);

// Perez et al. 1990 luminous efficacy models (lm/W), coefficients a, b, c, d per bin from
// gendaylit.c: diffuse K = a + bW + c cos Z + d ln Δ; direct K = max(0, a + bW + c e^{5.73 Z − 5} + dΔ).
// W: precipitable water (cm); Z: solar zenith (radians).
using PerezEfficacyRow = std::array<double, 4>;
const PerezEfficacyRow& perez_diffuse_efficacy_row(int bin);
const PerezEfficacyRow& perez_direct_efficacy_row(int bin);
double perez_diffuse_efficacy(const PerezCondition& condition, double sun_zenith_rad,
                              double precipitable_water_cm = 2.0);
double perez_direct_efficacy(const PerezCondition& condition, double sun_zenith_rad,
                             double precipitable_water_cm = 2.0);

}  // namespace probe
