// Perez all-weather sky: coefficient tables, clamps and the sky condition from measurements.
// Source for every table and rule here: LBNL-ETA/Radiance src/gen/gendaylit.c (coeff_perez[],
// the efficacy arrays) and src/gen/gendaymtx.c (the same, from Ian Ashdown's rewrite), after
// Perez, Seals & Michalsky 1993 and Perez et al. 1990, Solar Energy 44 (docs/formulas.md §5).
#include "probe/sky/perez_sky.h"

#include "probe/sky/air_mass.h"
#include "probe/core/error.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace probe {

namespace {

// Upper ε edges of bins 1…7 (bin 8 is everything above; gendaylit clamps ε below 12.01).
constexpr std::array<double, 7> kEpsilonEdges = {1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200};

// Perez et al. 1993 Table 1 (with erratum), as gendaylit.c coeff_perez[]: per bin, rows a…e,
// columns x1…x4 of p = x1 + x2 Z + Δ(x3 + x4 Z).
constexpr std::array<PerezBinTable, kPerezBins> kPerezTable = {{
    {{{1.3525, -0.2576, -0.2690, -1.4366}, {-0.7670, 0.0007, 1.2734, -0.1233},
      {2.8000, 0.6004, 1.2375, 1.0000}, {1.8734, 0.6297, 0.9738, 0.2809},
      {0.0356, -0.1246, -0.5718, 0.9938}}},
    {{{-1.2219, -0.7730, 1.4148, 1.1016}, {-0.2054, 0.0367, -3.9128, 0.9156},
      {6.9750, 0.1774, 6.4477, -0.1239}, {-1.5798, -0.5081, -1.7812, 0.1080},
      {0.2624, 0.0672, -0.2190, -0.4285}}},
    {{{-1.1000, -0.2515, 0.8952, 0.0156}, {0.2782, -0.1812, -4.5000, 1.1766},
      {24.7219, -13.0812, -37.7000, 34.8438}, {-5.0000, 1.5218, 3.9229, -2.6204},
      {-0.0156, 0.1597, 0.4199, -0.5562}}},
    {{{-0.5484, -0.6654, -0.2672, 0.7117}, {0.7234, -0.6219, -5.6812, 2.6297},
      {33.3389, -18.3000, -62.2500, 52.0781}, {-3.5000, 0.0016, 1.1477, 0.1062},
      {0.4659, -0.3296, -0.0876, -0.0329}}},
    {{{-0.6000, -0.3566, -2.5000, 2.3250}, {0.2937, 0.0496, -5.6812, 1.8415},
      {21.0000, -4.7656, -21.5906, 7.2492}, {-3.5000, -0.1554, 1.4062, 0.3988},
      {0.0032, 0.0766, -0.0656, -0.1294}}},
    {{{-1.0156, -0.3670, 1.0078, 1.4051}, {0.2875, -0.5328, -3.8500, 3.3750},
      {14.0000, -0.9999, -7.1406, 7.5469}, {-3.4000, -0.1078, -1.0750, 1.5702},
      {-0.0672, 0.4016, 0.3017, -0.4844}}},
    {{{-1.0000, 0.0211, 0.5025, -0.5119}, {-0.3000, 0.1922, 0.7023, -1.6317},
      {19.0000, -5.0000, 1.2438, -1.9094}, {-4.0000, 0.0250, 0.3844, 0.2656},
      {1.0468, -0.3788, -2.4517, 1.4656}}},
    {{{-1.0500, 0.0289, 0.4260, 0.3590}, {-0.3250, 0.1156, 0.7781, 0.0025},
      {31.0625, -14.5000, -46.1148, 55.3750}, {-7.2312, 0.4050, 13.3500, 0.6234},
      {1.5000, -0.6426, 1.8564, 0.5636}}},
}};

// Perez et al. 1990 Table 4 as gendaylit.c / gendaymtx.c DiffuseLumEff[] and DirectLumEff[].
constexpr std::array<PerezEfficacyRow, kPerezBins> kDiffuseEfficacy = {{
    {97.24, -0.46, 12.00, -8.91}, {107.22, 1.15, 0.59, -3.95}, {104.97, 2.96, -5.53, -8.77},
    {102.39, 5.59, -13.95, -13.90}, {100.71, 5.94, -22.75, -23.74}, {106.42, 3.83, -36.15, -28.83},
    {141.88, 1.90, -53.24, -14.03}, {152.23, 0.35, -45.27, -7.98},
}};
constexpr std::array<PerezEfficacyRow, kPerezBins> kDirectEfficacy = {{
    {57.20, -4.55, -2.98, 117.12}, {98.99, -3.46, -1.21, 12.38}, {109.83, -4.90, -1.71, -8.81},
    {110.34, -5.84, -1.99, -4.56}, {106.36, -3.97, -1.75, -6.16}, {107.19, -1.25, -1.51, -26.73},
    {105.75, 0.77, -1.26, -34.44}, {101.18, 1.58, -1.10, -8.29},
}};

// Source: gendaymtx.c DC_SolarConstantE and DC_SolarConstantL.
constexpr double kSolarConstantWm2 = 1367.0;
constexpr double kSolarConstantLux = 127500.0;

std::size_t bin_index(int bin) {
  if (bin < 1 || bin > kPerezBins) {
    throw UsageError("Perez clearness bin " + std::to_string(bin) + " is not 1-8");
  }
  return static_cast<std::size_t>(bin - 1);
}

void check_zenith(double sun_zenith_rad) {
  if (!(sun_zenith_rad >= 0.0 && sun_zenith_rad <= kPi / 2 + 1e-12)) {
    throw UsageError("Perez sky: the solar zenith angle must be within 0-90 deg");
  }
}

// gendaymtx.c CalcSkyParamFromIllum's limits: 1 ≤ ε ≤ 12, 0.01 ≤ Δ ≤ 0.6.
PerezCondition clamp_condition(double epsilon, double delta) {
  return {std::clamp(epsilon, 1.0, 12.0), std::clamp(delta, 0.01, 0.6)};
}

double sky_brightness(double diffuse_w_m2, double sun_zenith_rad, int day_of_year) {
  // Perez et al. 1990 eq. 2: Δ = E_d m / E₀, m = Kasten 1966 (gendaymtx.c CalcAirMass).
  const double m = relative_air_mass(kPi / 2 - sun_zenith_rad, AirMassModel::kKasten1966);
  return diffuse_w_m2 * m / (kSolarConstantWm2 * perez_eccentricity(day_of_year));
}

double sky_clearness(double diffuse, double direct_normal, double sun_zenith_rad) {
  // Perez et al. 1990 eq. 1, Z in radians.
  const double z3 = 1.041 * sun_zenith_rad * sun_zenith_rad * sun_zenith_rad;
  return ((diffuse + direct_normal) / diffuse + z3) / (1.0 + z3);
}

}  // namespace

int perez_bin(double epsilon) {
  int bin = 1;
  for (double edge : kEpsilonEdges) {
    if (epsilon < edge) return bin;
    ++bin;
  }
  return kPerezBins;
}

const PerezBinTable& perez_bin_table(int bin) { return kPerezTable[bin_index(bin)]; }

SkyCoefficients perez_coefficients(double epsilon, double delta, double sun_zenith_rad) {
  check_zenith(sun_zenith_rad);
  if (!std::isfinite(epsilon) || !std::isfinite(delta)) {
    throw UsageError("Perez sky: epsilon and delta must be finite numbers");
  }
  const double z = std::min(sun_zenith_rad, kPi / 2);
  const int bin = perez_bin(epsilon);
  const PerezCondition k = clamp_condition(epsilon, delta);
  double dl = k.delta;
  // gendaymtx.c CalcPerezParam: "Limit sky brightness" in bins 2–5.
  if (epsilon > 1.065 && epsilon < 2.8) dl = std::max(dl, 0.2);
  const PerezBinTable& x = perez_bin_table(bin);
  double p[5];
  for (std::size_t i = 0; i < 5; ++i) p[i] = x[i][0] + x[i][1] * z + dl * (x[i][2] + x[i][3] * z);
  if (bin == 1) {
    // Perez et al. 1993 eqs. 7–8 (bin 1 exceptions for c and d).
    p[2] = std::exp(std::pow(dl * (x[2][0] + x[2][1] * z), x[2][2])) - x[2][3];
    p[3] = -std::exp(dl * (x[3][0] + x[3][1] * z)) + x[3][2] + dl * x[3][3];
  }
  return {p[0], p[1], p[2], p[3], p[4]};
}

double perez_eccentricity(int day_of_year) {
  // Spencer 1971 as gendaymtx.c CalcEccentricity: Γ = 2π(n − 1)/365.
  const double g = 2.0 * kPi * (day_of_year - 1.0) / 365.0;
  return 1.00011 + 0.034221 * std::cos(g) + 0.00128 * std::sin(g) + 0.000719 * std::cos(2 * g) +
         0.000077 * std::sin(2 * g);
}

PerezCondition perez_condition_from_irradiance(double diffuse_horizontal_w_m2,
                                               double direct_normal_w_m2, double sun_zenith_rad,
                                               int day_of_year) {
  check_zenith(sun_zenith_rad);
  if (!(diffuse_horizontal_w_m2 > 0) || !(direct_normal_w_m2 >= 0) ||
      !std::isfinite(diffuse_horizontal_w_m2 + direct_normal_w_m2)) {
    throw UsageError("Perez sky: diffuse horizontal must be > 0 and direct normal >= 0");
  }
  return clamp_condition(sky_clearness(diffuse_horizontal_w_m2, direct_normal_w_m2, sun_zenith_rad),
                         sky_brightness(diffuse_horizontal_w_m2, sun_zenith_rad, day_of_year));
}

PerezCondition perez_condition_from_illuminance(double diffuse_horizontal_lux,
                                                double direct_normal_lux, double sun_zenith_rad,
                                                int day_of_year, double precipitable_water_cm) {
  check_zenith(sun_zenith_rad);
  if (!(diffuse_horizontal_lux > 0) || !(direct_normal_lux >= 0) ||
      !std::isfinite(diffuse_horizontal_lux + direct_normal_lux)) {
    throw UsageError("Perez sky: diffuse horizontal must be > 0 and direct normal >= 0");
  }
  // Start: the solar constants' ratio as efficacy (gendaymtx.c), then iterate.
  double diffuse = diffuse_horizontal_lux * kSolarConstantWm2 / kSolarConstantLux;
  double direct = direct_normal_lux * kSolarConstantWm2 / kSolarConstantLux;
  PerezCondition k = perez_condition_from_irradiance(diffuse, direct, sun_zenith_rad, day_of_year);
  for (int round = 0; round < 50; ++round) {
    const double new_diffuse =
        diffuse_horizontal_lux / perez_diffuse_efficacy(k, sun_zenith_rad, precipitable_water_cm);
    const double direct_efficacy = perez_direct_efficacy(k, sun_zenith_rad, precipitable_water_cm);
    // gendaymtx.c treats an efficacy ≤ 0.1 lm/W as no direct beam.
    const double new_direct = direct_efficacy > 0.1 ? direct_normal_lux / direct_efficacy : 0.0;
    if (!(new_diffuse > 0)) {
      throw UsageError("Perez sky: the diffuse efficacy model gives no irradiance here");
    }
    const bool converged = std::abs(new_diffuse - diffuse) <= 1e-9 * new_diffuse &&
                           std::abs(new_direct - direct) <= 1e-9 * std::max(new_direct, 1.0);
    diffuse = new_diffuse;
    direct = new_direct;
    k = perez_condition_from_irradiance(diffuse, direct, sun_zenith_rad, day_of_year);
    if (converged) break;
  }
  return k;
}

const PerezEfficacyRow& perez_diffuse_efficacy_row(int bin) { return kDiffuseEfficacy[bin_index(bin)]; }

const PerezEfficacyRow& perez_direct_efficacy_row(int bin) { return kDirectEfficacy[bin_index(bin)]; }

double perez_diffuse_efficacy(const PerezCondition& k, double sun_zenith_rad,
                              double precipitable_water_cm) {
  const PerezEfficacyRow& r = perez_diffuse_efficacy_row(perez_bin(k.epsilon));
  return r[0] + r[1] * precipitable_water_cm + r[2] * std::cos(sun_zenith_rad) +
         r[3] * std::log(k.delta);
}

double perez_direct_efficacy(const PerezCondition& k, double sun_zenith_rad,
                             double precipitable_water_cm) {
  const PerezEfficacyRow& r = perez_direct_efficacy_row(perez_bin(k.epsilon));
  return std::max(0.0, r[0] + r[1] * precipitable_water_cm +
                           r[2] * std::exp(5.73 * sun_zenith_rad - 5.0) + r[3] * k.delta);
}

}  // namespace probe
