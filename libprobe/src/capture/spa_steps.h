// The steps of the NREL Solar Position Algorithm (Reda & Andreas, NREL/TP-560-34302 rev. 2008),
// one function per step, named after the paper's quantities, with its equation numbers. Private
// to libprobe (solar_position.cpp, sun_events.cpp) and its tests, which check each intermediate
// value against the paper's worked example. Angles are degrees unless a name says otherwise.
#pragma once

#include "probe/core/math.h"

#include "probe/capture/solar_position.h"

#include <cmath>

namespace probe::spa {

// SPA's default refraction at sunrise/sunset, and the sun's mean radius the paper uses with it
// (the refraction correction is skipped below −(kSunRadius + kAtmosRefract), eq. 42 note).
constexpr double kAtmosRefractDeg = 0.5667;
constexpr double kSunRadiusDeg = 0.26667;

// 3.1 Time scales.
double julian_ephemeris_day(double jd, double delta_t_s);  // JDE, eq. 5
double julian_century(double jd);                          // JC, eq. 6
double julian_ephemeris_century(double jde);               // JCE, eq. 7
double julian_ephemeris_millennium(double jce);            // JME, eq. 8

// 3.2 Earth heliocentric position (eq. 9–12, Table A4.2).
double earth_heliocentric_longitude(double jme);  // L in [0, 360)
double earth_heliocentric_latitude(double jme);   // B
double earth_radius_vector(double jme);           // R, astronomical units

// 3.3 Geocentric position.
double geocentric_longitude(double l);  // Θ in [0, 360), eq. 13
double geocentric_latitude(double b);   // β, eq. 14

// 3.4 Nutation in longitude and obliquity (eq. 15–23, Table A4.3).
struct NutationArguments {
  double x[5];  // X0 … X4: D, M, M′, F, Ω (eq. 15–19), not reduced to [0, 360)
};
NutationArguments nutation_arguments(double jce);
struct Nutation {
  double longitude;  // Δψ, eq. 22
  double obliquity;  // Δε, eq. 23
};
Nutation nutation(double jce, const NutationArguments& x);

// 3.5 Obliquity of the ecliptic.
double mean_obliquity_arcsec(double jme);                             // ε0 (arcseconds), eq. 24
double true_obliquity(double mean_obliquity_arcsec, double delta_eps);  // ε, eq. 25

double aberration_correction(double r_au);                            // Δτ, eq. 26
double apparent_sun_longitude(double theta, double delta_psi, double delta_tau);  // λ, eq. 27

// 3.8 Sidereal time at Greenwich.
double mean_sidereal_time(double jd, double jc);                        // ν0 in [0, 360), eq. 28
double apparent_sidereal_time(double nu0, double delta_psi, double eps);  // ν, eq. 29

// 3.9–3.10 Geocentric equatorial coordinates.
double geocentric_right_ascension(double lambda, double eps, double beta);  // α in [0, 360), eq. 30
double geocentric_declination(double lambda, double eps, double beta);      // δ, eq. 31

// 3.11 Observer local hour angle H in [0, 360), positive west (observer longitude east positive).
double observer_hour_angle(double nu, double longitude, double alpha);  // eq. 32

// 3.12 Parallax: topocentric right ascension and declination.
double equatorial_horizontal_parallax(double r_au);  // ξ, eq. 33
struct ObserverTerms {
  double x;  // ρ cos φ′, eq. 35 (with u of eq. 34)
  double y;  // ρ sin φ′, eq. 36
};
ObserverTerms observer_terms(double latitude, double elevation_m);
double parallax_in_right_ascension(double x, double xi, double h, double delta);  // Δα, eq. 37
double topocentric_right_ascension(double alpha, double delta_alpha);             // α′, eq. 38
double topocentric_declination(double delta, double x, double y, double xi, double delta_alpha,
                               double h);  // δ′, eq. 39
double topocentric_hour_angle(double h, double delta_alpha);  // H′, eq. 40

// 3.14 Topocentric elevation and zenith.
double topocentric_elevation_no_refraction(double latitude, double delta_prime,
                                           double h_prime);  // e0, eq. 41
// Δe, eq. 42: SPA's refraction (pressure in hPa = mbar, temperature in °C); zero when the sun is
// below −(kSunRadiusDeg + atmos_refract).
double refraction_correction(double pressure_hpa, double temperature_c, double e0,
                             double atmos_refract = kAtmosRefractDeg);
// e = e0 + Δe (eq. 43); θ = 90 − e (eq. 44).

// 3.15 Topocentric azimuth.
double topocentric_astronomers_azimuth(double h_prime, double delta_prime,
                                       double latitude);  // Γ in [0, 360), from south, eq. 45
double topocentric_azimuth(double gamma);                 // Φ = Γ + 180 in [0, 360), eq. 46

// A.1 Equation of time.
double sun_mean_longitude(double jme);  // M, eq. A2
double equation_of_time_min(double m, double alpha, double delta_psi, double eps);  // E, eq. A1

// Everything up to the geocentric sun (eq. 4–31) for one instant: what the position needs, and
// what A.2 needs at 0 TT of three days.
struct Geocentric {
  double jd, jc, jde, jce, jme;
  double l, b, r;  // heliocentric L, B (degrees) and R (AU)
  double theta, beta;
  NutationArguments args;
  Nutation nut;
  double eps0_arcsec, eps;
  double delta_tau, lambda;
  double nu0, nu;
  double alpha, delta;
};
Geocentric geocentric(double jd_ut1, double delta_t_s);

// The full position at a UT1 Julian day with ΔT given; no input checking (solar_position() does
// that). atmos_refract: as in eq. 42.
SolarPosition position_at(double jd_ut1, double delta_t_s, const Site& site,
                          double atmos_refract = kAtmosRefractDeg);

// Range checks shared by the public functions; throw probe::UsageError naming the field.
void check_site(const Site& site);
// Returns the ΔT to use for the UTC Julian day: scales.delta_t_s if given (checked), else
// delta_t_model(); also checks scales.dut1_s.
double delta_t_for(double jd_utc, const TimeScales& scales);
// The UTC instant must be in the SPA's years −2000…6000 as well as valid (check_instant).
void check_spa_instant(const UtcInstant& t, const char* what);

}  // namespace probe::spa
