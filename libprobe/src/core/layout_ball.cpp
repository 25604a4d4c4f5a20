// Mirror-ball pixel weights in closed form.
//
// Why: with θ = 2 asin r (angle from −Z) the ball is an equal-area map up to a factor 4:
//   dΩ = sin θ dθ dψ = 2r√(1−r²) · 2/√(1−r²) dr dψ = 4 r dr dψ = 4 du dv,
// and d_y = sin θ · v/r = 2v√(1−r²). Over a rectangle R = [u0, u1] × [v0, v1] ∩ disc:
//   Ω  = 4 · area(R ∩ disc)
//   up = ∫∫ 8 v √(1 − u² − v²) dv du
//      = (8/3) ∫_{u0}^{u1} [(a0² − u²)₊^{3/2} − (a1² − u²)₊^{3/2}] du,   a_k² = 1 − v_k²,
// and ∫ (a² − u²)^{3/2} du = (u/8)(5a² − 2u²)√(a² − u²) + (3a⁴/8) asin(u/a) for |u| ≤ a.
#include "core/layout_internal.h"

#include <algorithm>
#include <cmath>

namespace probe::layout_detail {

namespace {

// Chord half-width a = √(1 − v²) of the unit disc at height v (0 beyond the disc).
double half_chord(double v) { return std::sqrt(std::max(0.0, (1.0 - v) * (1.0 + v))); }

// ∫_0^u √(1 − t²) dt for |u| ≤ 1.
double circle_antiderivative(double u) {
  return 0.5 * (u * std::sqrt(std::max(0.0, (1.0 - u) * (1.0 + u))) + std::asin(u));
}

// ∫_0^u (a² − t²)^{3/2} dt for |u| ≤ a.
double cap_antiderivative(double a, double u) {
  if (a <= 0.0) return 0.0;
  const double a2 = a * a;
  const double root = std::sqrt(std::max(0.0, (a - u) * (a + u)));
  const double ratio = std::clamp(u / a, -1.0, 1.0);
  return u / 8.0 * (5.0 * a2 - 2.0 * u * u) * root + 3.0 * a2 * a2 / 8.0 * std::asin(ratio);
}

// Area of {(u, w) : u ∈ [u0, u1], v ≤ w ≤ √(1 − u²)}, the disc above height v ≥ 0.
double area_above(double u0, double u1, double v) {
  const double a = half_chord(v);
  const double lo = std::clamp(u0, -a, a);
  const double hi = std::clamp(u1, -a, a);
  if (hi <= lo) return 0.0;
  return circle_antiderivative(hi) - circle_antiderivative(lo) - v * (hi - lo);
}

// ∫_{u0}^{u1} (a² − u²)₊^{3/2} du.
double cap_integral(double u0, double u1, double a) {
  const double lo = std::clamp(u0, -a, a);
  const double hi = std::clamp(u1, -a, a);
  if (hi <= lo) return 0.0;
  return cap_antiderivative(a, hi) - cap_antiderivative(a, lo);
}

}  // namespace

Moments ball_upper_moments(double u0, double u1, double v0, double v1) {
  Moments m;
  const double far_r2 = std::max(u0 * u0, u1 * u1) + v1 * v1;
  // Why: a rectangle wholly inside the disc has its area exactly, without the cancellation of
  // the clipped formula.
  const double area = far_r2 <= 1.0 ? (u1 - u0) * (v1 - v0)
                                    : area_above(u0, u1, v0) - area_above(u0, u1, v1);
  m.omega = 4.0 * std::max(0.0, area);
  const double up =
      8.0 / 3.0 * (cap_integral(u0, u1, half_chord(v0)) - cap_integral(u0, u1, half_chord(v1)));
  m.up = std::max(0.0, up);
  return m;
}

}  // namespace probe::layout_detail
