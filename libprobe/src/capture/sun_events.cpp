// Events of the sun's day: sunrise, transit and sunset as SPA appendix A.2 computes them; every
// instant at which the sun has a given elevation (roots of the full SPA elevation); a probe's
// orientation from where its sun is.
#include "probe/core/error.h"
#include "probe/capture/solar_position.h"
#include "probe/core/math.h"
#include "capture/spa_steps.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace probe {
namespace {

double limit_zero2one(double x) { return x - std::floor(x); }

// Brent's method (R. P. Brent, Algorithms for Minimization without Derivatives, 1973, ch. 4):
// inverse quadratic interpolation or secant steps, falling back to bisection whenever they would
// not shrink the bracket fast enough. f(a) and f(b) must have opposite signs; returns x with the
// root within tol of it.
template <typename F>
double brent_root(F&& f, double a, double b, double fa, double fb, double tol) {
  double c = b, fc = fb, d = b - a, e = d;
  for (int iter = 0; iter < 200; ++iter) {
    if ((fb > 0.0) == (fc > 0.0)) {  // keep the root between b and c
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {  // b is the best estimate so far
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * 2.2e-16 * std::abs(b) + 0.5 * tol;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol1 || fb == 0.0) return b;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      double p, q;
      const double s = fb / fa;
      if (a == c) {  // secant
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {  // inverse quadratic through a, b, c
        const double qa = fa / fc, r = fb / fc;
        p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = e = m;
      }
    } else {
      d = e = m;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol1 ? d : (m > 0.0 ? tol1 : -tol1);
    fb = f(b);
  }
  return b;
}

// Golden-section search for the maximum of g on [a, b] (g unimodal there), to within tol.
template <typename G>
double golden_max(G&& g, double a, double b, double tol) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double g1 = g(x1), g2 = g(x2);
  while (b - a > tol) {
    if (g1 < g2) {
      a = x1;
      x1 = x2;
      g1 = g2;
      x2 = a + r * (b - a);
      g2 = g(x2);
    } else {
      b = x2;
      x2 = x1;
      g2 = g1;
      x1 = b - r * (b - a);
      g1 = g(x1);
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

SunDay sun_day(const UtcInstant& day, const Site& site, const TimeScales& scales,
               double atmos_refract_deg) {
  spa::check_spa_instant(day, "sunrise/sunset date");
  spa::check_site(site);
  if (!(std::abs(atmos_refract_deg) <= 5.0)) {
    std::ostringstream s;
    s << "horizon refraction " << atmos_refract_deg << " deg is outside [-5, 5]";
    throw UsageError(s.str());
  }
  const double jd0 = julian_day(UtcInstant{day.year, day.month, day.day, 0, 0, 0.0});
  const double delta_t = spa::delta_t_for(jd0 + 0.5, scales);
  const double phi = deg_to_rad(site.latitude_deg);
  const double sigma = site.longitude_deg;

  // A.2 steps 1–2: ν at 0 UT, and α, δ at 0 TT of the day before, the day and the day after,
  // all with ΔT = 0 (the fractions of day below are of UT, ΔT enters in step 8).
  const spa::Geocentric before = spa::geocentric(jd0 - 1.0, 0.0);
  const spa::Geocentric today = spa::geocentric(jd0, 0.0);
  const spa::Geocentric after = spa::geocentric(jd0 + 1.0, 0.0);
  const double nu = today.nu;

  // Step 3: approximate transit, as a fraction of the day.
  const double m0 = (today.alpha - sigma - nu) / 360.0;
  // Step 4: the hour angle at which the sun's centre is at h0′ (upper limb on the refracted
  // horizon). No solution: the sun stays above (polar day) or below (polar night) all day.
  const double h0_prime = -(spa::kSunRadiusDeg + atmos_refract_deg);
  const double cos_h0 = (std::sin(deg_to_rad(h0_prime)) - std::sin(phi) * std::sin(deg_to_rad(today.delta))) /
                        (std::cos(phi) * std::cos(deg_to_rad(today.delta)));
  const bool has_events = std::abs(cos_h0) <= 1.0;
  const double h0 = has_events ? rad_to_deg(std::acos(cos_h0)) : 0.0;

  // Steps 5–6: transit, sunrise, sunset fractions, limited to [0, 1).
  const double m[3] = {limit_zero2one(m0), limit_zero2one(m0 - h0 / 360.0),
                       limit_zero2one(m0 + h0 / 360.0)};

  // Step 9's interpolation differences. Why wrap_deg_180: the paper limits a and b "to 0–1" when
  // α passes 360°, which leaves a one-degree error there (four minutes on the day's events
  // around the March equinox); the true daily change of α is about +1°.
  const double a_alpha = wrap_deg_180(today.alpha - before.alpha);
  const double b_alpha = wrap_deg_180(after.alpha - today.alpha);
  const double a_delta = today.delta - before.delta;
  const double b_delta = after.delta - today.delta;
  auto interpolate = [](double y0, double a, double b, double n) {
    return y0 + n * (a + b + (b - a) * n) / 2.0;  // c = b − a
  };

  double h_prime[3], delta_prime[3], h[3];
  for (int i = 0; i < 3; ++i) {
    const double nu_i = nu + 360.985647 * m[i];            // step 7
    const double n = m[i] + delta_t / 86400.0;             // step 8
    const double alpha_i = interpolate(today.alpha, a_alpha, b_alpha, n);  // step 9
    delta_prime[i] = interpolate(today.delta, a_delta, b_delta, n);
    h_prime[i] = wrap_deg_180(nu_i + sigma - alpha_i);          // step 10
    h[i] = rad_to_deg(std::asin(std::sin(phi) * std::sin(deg_to_rad(delta_prime[i])) +
                         std::cos(phi) * std::cos(deg_to_rad(delta_prime[i])) *
                             std::cos(deg_to_rad(h_prime[i]))));  // step 11
  }
  // Steps 12–14: transit, sunrise and sunset with one correction each.
  const double transit = m[0] - h_prime[0] / 360.0;
  auto corrected = [&](int i) {
    return m[i] + (h[i] - h0_prime) / (360.0 * std::cos(deg_to_rad(delta_prime[i])) * std::cos(phi) *
                                       std::sin(deg_to_rad(h_prime[i])));
  };

  // The fractions are of the UT1 day; UTC = UT1 − (UT1 − UTC).
  auto to_utc = [&](double fraction) {
    return instant_from_julian_day(jd0 + fraction - scales.dut1_s / 86400.0);
  };
  SunDay out;
  out.transit = to_utc(transit);
  out.transit_elevation_deg =
      90.0 - spa::position_at(jd0 + transit, delta_t, site, atmos_refract_deg).zenith_deg;
  if (has_events) {
    out.sunrise = to_utc(corrected(1));
    out.sunset = to_utc(corrected(2));
    out.rises = out.sets = true;
  }
  return out;
}

std::vector<ElevationCrossing> times_at_elevation(const UtcInstant& from, double hours,
                                                  const Site& site, double elevation_deg,
                                                  bool apparent, const TimeScales& scales) {
  spa::check_spa_instant(from, "search start");
  spa::check_site(site);
  constexpr double kMaxHours = 366.0 * 24.0;
  if (!(hours > 0.0 && hours <= kMaxHours)) {
    std::ostringstream s;
    s << "search window of " << hours << " hours is outside (0, " << kMaxHours << "]";
    throw UsageError(s.str());
  }
  if (!(elevation_deg >= -90.0 && elevation_deg <= 90.0)) {
    std::ostringstream s;
    s << "solar elevation " << elevation_deg << " deg is outside [-90, 90]";
    throw UsageError(s.str());
  }
  const double jd_from = julian_day(from);
  spa::delta_t_for(jd_from, scales);  // checks the time scales once, before the search

  // Everything below works in seconds s after `from` (UTC, continuous).
  auto position = [&](double s) {
    const double jd_utc = jd_from + s / 86400.0;
    return spa::position_at(jd_utc + scales.dut1_s / 86400.0, spa::delta_t_for(jd_utc, scales),
                            site);
  };
  auto f = [&](double s) {
    const SolarPosition p = position(s);
    return 90.0 - (apparent ? p.zenith_deg : p.true_zenith_deg) - elevation_deg;
  };

  // Why a 10-minute grid: the sun's elevation changes by at most 2.5° in it and has at most one
  // extremum (transit or its opposite) within any 12 hours, so each crossing is either a sign
  // change between grid points or, when the target is within a grid step's change of an
  // extremum, a pair on both sides of it (handled below). One step beyond each end lets the
  // search see extrema at the window's edges.
  constexpr double kStep = 600.0;
  const double span = hours * 3600.0;
  const int steps = static_cast<int>(std::ceil(span / kStep));
  std::vector<double> t, v;
  for (int k = -1; k <= steps + 1; ++k) {
    t.push_back(k * kStep);
    v.push_back(f(k * kStep));
  }
  auto above = [](double x) { return x > 0.0; };
  std::vector<std::pair<double, double>> brackets;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    if (above(v[k]) != above(v[k + 1])) brackets.emplace_back(t[k], t[k + 1]);
  }
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    const bool same_side = above(v[k - 1]) == above(v[k]) && above(v[k]) == above(v[k + 1]);
    const bool extremum = (v[k] - v[k - 1]) * (v[k + 1] - v[k]) < 0.0;
    if (!same_side || !extremum) continue;
    const double sign = v[k] > v[k - 1] ? 1.0 : -1.0;  // maximum or minimum
    const double te =
        golden_max([&](double s) { return sign * f(s); }, t[k - 1], t[k + 1], 0.01);
    if (above(f(te)) != above(v[k])) {  // the target lies between the grid and the extremum
      brackets.emplace_back(t[k - 1], te);
      brackets.emplace_back(te, t[k + 1]);
    }
  }

  std::vector<std::pair<double, ElevationCrossing>> found;  // (seconds after `from`, crossing)
  for (const auto& [a, b] : brackets) {
    const double fa = f(a), fb = f(b);
    const double s = brent_root(f, a, b, fa, fb, 1e-3);
    if (s < 0.0 || s >= span) continue;
    // Apparent elevation jumps by ~0.6° where SPA switches refraction off (e0 = −0.8333°):
    // a "root" there is a step, not a crossing. Real roots leave < 1e-5°.
    if (std::abs(f(s)) > 1e-4) continue;
    ElevationCrossing c;
    c.utc = instant_from_julian_day(jd_from + s / 86400.0);
    c.azimuth_deg = position(s).azimuth_deg;
    c.rising = fb > fa;  // also right when a grid point sits exactly on the crossing (fa = 0)
    found.emplace_back(s, c);
  }
  std::sort(found.begin(), found.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<ElevationCrossing> out;
  for (std::size_t i = 0; i < found.size(); ++i) {
    // The same crossing reached from two brackets (a grid point exactly on it).
    if (i > 0 && found[i].first - found[i - 1].first < 0.01) continue;
    out.push_back(found[i].second);
  }
  return out;
}

double orientation_from_sun(double map_azimuth_deg, double compass_azimuth_deg) {
  if (!std::isfinite(map_azimuth_deg) || !std::isfinite(compass_azimuth_deg)) {
    throw UsageError("sun azimuths for the orientation must be finite");
  }
  // docs/conventions.md, Frames: compass azimuth = map azimuth + orientation.
  return wrap_deg_180(compass_azimuth_deg - map_azimuth_deg);
}

}  // namespace probe
