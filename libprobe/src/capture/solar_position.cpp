// The NREL Solar Position Algorithm, written from the publication: I. Reda and A. Andreas,
// "Solar position algorithm for solar radiation applications", Solar Energy 76 (2004) 577–589;
// NREL/TP-560-34302, revised January 2008 (equation numbers below are the report's). The
// periodic-term tables are data in spa_terms.inc.
#include "probe/capture/solar_position.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "capture/spa_steps.h"

#include <cmath>
#include <iterator>
#include <sstream>
#include <string>

namespace probe {
namespace spa {
namespace {

struct PeriodicTerm {
  double a, b, c;
};
struct NutationTerm {
  int y[5];
  double a, b, c, d;
};
#include "capture/spa_terms.inc"

constexpr double kJ2000 = 2451545.0;           // JD of 2000-01-01T12:00 TT
constexpr double kSunRadiusKm = 695700.0;      // IAU 2015 Resolution B3 nominal solar radius
constexpr double kAuKm = 149597870.7;          // IAU 2012 astronomical unit
constexpr double kEarthRadiusM = 6378140.0;    // SPA's equatorial radius (eq. 35–36)
constexpr double kEarthFlattening = 0.99664719;  // SPA's b/a (eq. 34, 36)

// One series of eq. 9: Σ A cos(B + C·JME).
template <std::size_t N>
double series(const PeriodicTerm (&terms)[N], double jme) {
  double s = 0.0;
  for (const PeriodicTerm& t : terms) s += t.a * std::cos(t.b + t.c * jme);
  return s;
}

std::string range_error(const char* what, double value, const char* range) {
  std::ostringstream s;
  s << what << " " << value << " is outside " << range;
  return s.str();
}

}  // namespace

// 3.1 ---------------------------------------------------------------------------------------

double julian_ephemeris_day(double jd, double delta_t_s) { return jd + delta_t_s / 86400.0; }
double julian_century(double jd) { return (jd - kJ2000) / 36525.0; }
double julian_ephemeris_century(double jde) { return (jde - kJ2000) / 36525.0; }
double julian_ephemeris_millennium(double jce) { return jce / 10.0; }

// 3.2 Eq. 9–12: each quantity is (X0 + X1·JME + X2·JME² + …) / 10⁸, Xi a series of Table A4.2.

double earth_heliocentric_longitude(double jme) {
  const double sum =
      series(kL0, jme) +
      jme * (series(kL1, jme) +
             jme * (series(kL2, jme) +
                    jme * (series(kL3, jme) + jme * (series(kL4, jme) + jme * series(kL5, jme)))));
  return wrap_deg_360(rad_to_deg(sum / 1e8));
}

double earth_heliocentric_latitude(double jme) {
  return rad_to_deg((series(kB0, jme) + jme * series(kB1, jme)) / 1e8);
}

double earth_radius_vector(double jme) {
  const double sum =
      series(kR0, jme) +
      jme * (series(kR1, jme) +
             jme * (series(kR2, jme) + jme * (series(kR3, jme) + jme * series(kR4, jme))));
  return sum / 1e8;
}

// 3.3 The sun seen from the Earth's centre is opposite the Earth seen from the sun.

double geocentric_longitude(double l) { return wrap_deg_360(l + 180.0); }
double geocentric_latitude(double b) { return -b; }

// 3.4 ---------------------------------------------------------------------------------------

NutationArguments nutation_arguments(double jce) {
  const double t = jce, t2 = jce * jce, t3 = t2 * jce;
  NutationArguments x;
  x.x[0] = 297.85036 + 445267.111480 * t - 0.0019142 * t2 + t3 / 189474.0;  // D, eq. 15
  x.x[1] = 357.52772 + 35999.050340 * t - 0.0001603 * t2 - t3 / 300000.0;   // M, eq. 16
  x.x[2] = 134.96298 + 477198.867398 * t + 0.0086972 * t2 + t3 / 56250.0;   // M′, eq. 17
  x.x[3] = 93.27191 + 483202.017538 * t - 0.0036825 * t2 + t3 / 327270.0;   // F, eq. 18
  x.x[4] = 125.04452 - 1934.136261 * t + 0.0020708 * t2 + t3 / 450000.0;    // Ω, eq. 19
  return x;
}

Nutation nutation(double jce, const NutationArguments& x) {
  double dpsi = 0.0, deps = 0.0;
  for (const NutationTerm& term : kNutation) {
    double arg = 0.0;  // Σ Xj·Yij
    for (int j = 0; j < 5; ++j) arg += x.x[j] * term.y[j];
    dpsi += (term.a + term.b * jce) * std::sin(deg_to_rad(arg));  // eq. 20
    deps += (term.c + term.d * jce) * std::cos(deg_to_rad(arg));  // eq. 21
  }
  // The table is in units of 0.0001″; 36 000 000 of them make a degree (eq. 22–23).
  return {dpsi / 36000000.0, deps / 36000000.0};
}

// 3.5–3.7 -----------------------------------------------------------------------------------

double mean_obliquity_arcsec(double jme) {
  const double u = jme / 10.0;  // eq. 24: U = JME/10, Laskar's polynomial
  static constexpr double c[] = {84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67,
                                 -39.05,    7.12,     27.87, 5.79,    2.45};
  double v = 0.0;
  for (std::size_t i = std::size(c); i-- > 0;) v = v * u + c[i];
  return v;
}

double true_obliquity(double mean_obliquity_arcsec, double delta_eps) {
  return mean_obliquity_arcsec / 3600.0 + delta_eps;
}

double aberration_correction(double r_au) { return -20.4898 / (3600.0 * r_au); }

double apparent_sun_longitude(double theta, double delta_psi, double delta_tau) {
  return theta + delta_psi + delta_tau;
}

// 3.8 ---------------------------------------------------------------------------------------

double mean_sidereal_time(double jd, double jc) {
  return wrap_deg_360(280.46061837 + 360.98564736629 * (jd - kJ2000) + 0.000387933 * jc * jc -
                       jc * jc * jc / 38710000.0);
}

double apparent_sidereal_time(double nu0, double delta_psi, double eps) {
  return nu0 + delta_psi * std::cos(deg_to_rad(eps));  // the equation of the equinoxes
}

// 3.9–3.11 ----------------------------------------------------------------------------------

double geocentric_right_ascension(double lambda, double eps, double beta) {
  const double l = deg_to_rad(lambda), e = deg_to_rad(eps), b = deg_to_rad(beta);
  return wrap_deg_360(
      rad_to_deg(std::atan2(std::sin(l) * std::cos(e) - std::tan(b) * std::sin(e), std::cos(l))));
}

double geocentric_declination(double lambda, double eps, double beta) {
  const double l = deg_to_rad(lambda), e = deg_to_rad(eps), b = deg_to_rad(beta);
  return rad_to_deg(std::asin(std::sin(b) * std::cos(e) + std::cos(b) * std::sin(e) * std::sin(l)));
}

double observer_hour_angle(double nu, double longitude, double alpha) {
  return wrap_deg_360(nu + longitude - alpha);
}

// 3.12–3.13 ---------------------------------------------------------------------------------

double equatorial_horizontal_parallax(double r_au) { return 8.794 / (3600.0 * r_au); }

ObserverTerms observer_terms(double latitude, double elevation_m) {
  const double phi = deg_to_rad(latitude);
  const double u = std::atan(kEarthFlattening * std::tan(phi));  // eq. 34
  return {std::cos(u) + elevation_m / kEarthRadiusM * std::cos(phi),
          kEarthFlattening * std::sin(u) + elevation_m / kEarthRadiusM * std::sin(phi)};
}

double parallax_in_right_ascension(double x, double xi, double h, double delta) {
  const double sxi = std::sin(deg_to_rad(xi)), hr = deg_to_rad(h);
  return rad_to_deg(std::atan2(-x * sxi * std::sin(hr), std::cos(deg_to_rad(delta)) - x * sxi * std::cos(hr)));
}

double topocentric_right_ascension(double alpha, double delta_alpha) { return alpha + delta_alpha; }

double topocentric_declination(double delta, double x, double y, double xi, double delta_alpha,
                               double h) {
  const double sxi = std::sin(deg_to_rad(xi)), d = deg_to_rad(delta);
  return rad_to_deg(std::atan2((std::sin(d) - y * sxi) * std::cos(deg_to_rad(delta_alpha)),
                        std::cos(d) - x * sxi * std::cos(deg_to_rad(h))));
}

double topocentric_hour_angle(double h, double delta_alpha) { return h - delta_alpha; }

// 3.14 --------------------------------------------------------------------------------------

double topocentric_elevation_no_refraction(double latitude, double delta_prime, double h_prime) {
  const double phi = deg_to_rad(latitude), d = deg_to_rad(delta_prime);
  return rad_to_deg(std::asin(std::sin(phi) * std::sin(d) +
                       std::cos(phi) * std::cos(d) * std::cos(deg_to_rad(h_prime))));
}

double refraction_correction(double pressure_hpa, double temperature_c, double e0,
                             double atmos_refract) {
  // Why the cut-off: the formula (Bennett's, scaled for P and T) is for a sun above the
  // horizon; SPA stops refracting once the upper limb is below the refracted horizon.
  if (e0 < -(kSunRadiusDeg + atmos_refract)) return 0.0;
  return (pressure_hpa / 1010.0) * (283.0 / (273.0 + temperature_c)) * 1.02 /
         (60.0 * std::tan(deg_to_rad(e0 + 10.3 / (e0 + 5.11))));
}

// 3.15 --------------------------------------------------------------------------------------

double topocentric_astronomers_azimuth(double h_prime, double delta_prime, double latitude) {
  const double h = deg_to_rad(h_prime), phi = deg_to_rad(latitude);
  return wrap_deg_360(rad_to_deg(std::atan2(
      std::sin(h), std::cos(h) * std::sin(phi) - std::tan(deg_to_rad(delta_prime)) * std::cos(phi))));
}

double topocentric_azimuth(double gamma) { return wrap_deg_360(gamma + 180.0); }

// A.1 ---------------------------------------------------------------------------------------

double sun_mean_longitude(double jme) {
  const double t = jme, t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
  return wrap_deg_360(280.4664567 + 360007.6982779 * t + 0.03032028 * t2 + t3 / 49931.0 -
                       t4 / 15300.0 - t5 / 2000000.0);
}

double equation_of_time_min(double m, double alpha, double delta_psi, double eps) {
  // E in degrees, then 4 minutes of time per degree, brought into ±20 minutes.
  double e = 4.0 * wrap_deg_360(m - 0.0057183 - alpha + delta_psi * std::cos(deg_to_rad(eps)));
  if (e > 20.0) e -= 1440.0;
  if (e < -20.0) e += 1440.0;
  return e;
}

// The chain ---------------------------------------------------------------------------------

Geocentric geocentric(double jd_ut1, double delta_t_s) {
  Geocentric g;
  g.jd = jd_ut1;
  g.jc = julian_century(g.jd);
  g.jde = julian_ephemeris_day(g.jd, delta_t_s);
  g.jce = julian_ephemeris_century(g.jde);
  g.jme = julian_ephemeris_millennium(g.jce);
  g.l = earth_heliocentric_longitude(g.jme);
  g.b = earth_heliocentric_latitude(g.jme);
  g.r = earth_radius_vector(g.jme);
  g.theta = geocentric_longitude(g.l);
  g.beta = geocentric_latitude(g.b);
  g.args = nutation_arguments(g.jce);
  g.nut = nutation(g.jce, g.args);
  g.eps0_arcsec = mean_obliquity_arcsec(g.jme);
  g.eps = true_obliquity(g.eps0_arcsec, g.nut.obliquity);
  g.delta_tau = aberration_correction(g.r);
  g.lambda = apparent_sun_longitude(g.theta, g.nut.longitude, g.delta_tau);
  g.nu0 = mean_sidereal_time(g.jd, g.jc);
  g.nu = apparent_sidereal_time(g.nu0, g.nut.longitude, g.eps);
  g.alpha = geocentric_right_ascension(g.lambda, g.eps, g.beta);
  g.delta = geocentric_declination(g.lambda, g.eps, g.beta);
  return g;
}

SolarPosition position_at(double jd_ut1, double delta_t_s, const Site& site,
                          double atmos_refract) {
  const Geocentric g = geocentric(jd_ut1, delta_t_s);
  const double phi = site.latitude_deg;
  const double h = observer_hour_angle(g.nu, site.longitude_deg, g.alpha);
  const double xi = equatorial_horizontal_parallax(g.r);
  const ObserverTerms obs = observer_terms(phi, site.elevation_m);
  const double delta_alpha = parallax_in_right_ascension(obs.x, xi, h, g.delta);
  const double delta_prime = topocentric_declination(g.delta, obs.x, obs.y, xi, delta_alpha, h);
  const double h_prime = topocentric_hour_angle(h, delta_alpha);
  const double e0 = topocentric_elevation_no_refraction(phi, delta_prime, h_prime);
  const double de = refraction_correction(site.pressure_hpa, site.temperature_c, e0, atmos_refract);
  const double azimuth =
      topocentric_azimuth(topocentric_astronomers_azimuth(h_prime, delta_prime, phi));

  SolarPosition p;
  p.zenith_deg = 90.0 - (e0 + de);  // eq. 43–44
  p.azimuth_deg = azimuth;
  p.true_zenith_deg = 90.0 - e0;
  p.true_azimuth_deg = azimuth;
  p.refraction_deg = de;
  p.declination_deg = delta_prime;
  p.hour_angle_deg = wrap_deg_180(h_prime);
  p.equation_of_time_min =
      equation_of_time_min(sun_mean_longitude(g.jme), g.alpha, g.nut.longitude, g.eps);
  p.earth_sun_distance_au = g.r;
  // Geocentric distance: the observer's offset changes the radius by < 1e-5°.
  p.angular_radius_deg = rad_to_deg(std::asin(kSunRadiusKm / (g.r * kAuKm)));
  p.julian_day_ut1 = jd_ut1;
  p.delta_t_s = delta_t_s;
  return p;
}

// Checks ------------------------------------------------------------------------------------

void check_site(const Site& site) {
  // `!(a <= x && x <= b)` so that NaN fails too.
  if (!(site.latitude_deg >= -90.0 && site.latitude_deg <= 90.0)) {
    throw UsageError(range_error("latitude (deg)", site.latitude_deg, "[-90, 90]"));
  }
  if (!(site.longitude_deg >= -180.0 && site.longitude_deg <= 180.0)) {
    throw UsageError(range_error("longitude (deg)", site.longitude_deg, "[-180, 180]"));
  }
  // Plausible ranges: from below the Dead Sea shore to the edge of space; from a vacuum to above
  // the highest sea-level pressure ever recorded (1084 hPa); the coldest and hottest air
  // measured, with margin. They also catch wrong units (Pa, K).
  if (!(site.elevation_m >= -1000.0 && site.elevation_m <= 100000.0)) {
    throw UsageError(range_error("elevation (m)", site.elevation_m, "[-1000, 100000]"));
  }
  if (!(site.pressure_hpa > 0.0 && site.pressure_hpa <= 1200.0)) {
    throw UsageError(range_error("air pressure (hPa)", site.pressure_hpa, "(0, 1200]"));
  }
  if (!(site.temperature_c >= -100.0 && site.temperature_c <= 100.0)) {
    throw UsageError(range_error("air temperature (°C)", site.temperature_c, "[-100, 100]"));
  }
}

double delta_t_for(double jd_utc, const TimeScales& scales) {
  // |UT1 − UTC| < 0.9 s is what UTC's leap seconds guarantee.
  if (!(std::abs(scales.dut1_s) <= 1.0)) {
    throw UsageError(range_error("UT1 - UTC (s)", scales.dut1_s, "[-1, 1]"));
  }
  if (std::isnan(scales.delta_t_s)) {
    // Decimal year, continuous (Espenak–Meeus take the middle of each month; the difference is
    // below half a day, a few milliseconds of ΔT).
    return delta_t_model(2000.0 + (jd_utc - 2451544.5) / 365.2425);
  }
  // ΔT reaches ~56 000 s at the ends of the SPA's years −2000…6000.
  if (!(std::abs(scales.delta_t_s) <= 100000.0)) {
    throw UsageError(range_error("Delta T (s)", scales.delta_t_s, "[-100000, 100000]"));
  }
  return scales.delta_t_s;
}

void check_spa_instant(const UtcInstant& t, const char* what) {
  check_instant(t, what);
  if (t.year < -2000 || t.year > 6000) {
    throw UsageError(std::string(what) + ": year " + std::to_string(t.year) +
                     " is outside the solar position algorithm's range [-2000, 6000]");
  }
}

}  // namespace spa

SolarPosition solar_position(const UtcInstant& utc, const Site& site, const TimeScales& scales) {
  spa::check_spa_instant(utc, "time");
  spa::check_site(site);
  const double jd_utc = julian_day(utc);
  const double delta_t = spa::delta_t_for(jd_utc, scales);
  return spa::position_at(jd_utc + scales.dut1_s / 86400.0, delta_t, site);
}

}  // namespace probe
