// Angular-map (Debevec light probe) pixel weights by Green's theorem.
//
// Why: with θ = π r (angle from −Z) and (u, v) = r (cos ψ, sin ψ),
//   dΩ = sin θ dθ dψ = π sin(πr)/r du dv,   d_y dΩ = π v sin²(πr)/r² du dv.
// Neither has an elementary double integral over a rectangle, but both are divergences of
// radial fields, so each becomes a boundary integral of a smooth (entire) function:
//   Ω:  F = k(r) (u, v),     k = G/r², G(r) = 1 − cos πr = 2 sin²(πr/2).
//       div F = 2k + r k' = G'/r = π sin(πr)/r.
//   up: F = h(r) v (u, v),   h = A/r², r A(r) = πr/2 − sin(2πr)/4.
//       div F = v (3h + r h') = v (rA)'/r² = v (π/2)(1 − cos 2πr)/r² = π v sin²(πr)/r².
// k and h are even entire functions of r (k → π²/2, h → 2π³/6 at r = 0), so on every straight
// edge the integrand is analytic and Gauss–Legendre converges to rounding with a few nodes.
// The boundary of pixel ∩ disc is: edge segments inside the disc (F·n = ±k·u, ±k·v,
// ±h·v·u, ±h·v²), plus arcs of the rim r = 1 where F·n = G(1) = 2 for Ω and
// F·n = A(1) sin ψ = (π/2) sin ψ for up, integrated in closed form.
// Checks: the whole disc gives Ω = 2 · 2π = 4π; the upper half disc gives up = (π/2)·2 = π
// (its flat edge v = 0 carries no flux since F ∝ v).
#include "core/layout_internal.h"
#include "probe/core/math.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace probe::layout_detail {

namespace {

constexpr int kMaxGaussOrder = 16;

// Gauss–Legendre nodes and weights on [−1, 1], by Newton iteration on P_n.
struct GaussRule {
  int order = 0;
  std::array<double, kMaxGaussOrder> node{};
  std::array<double, kMaxGaussOrder> weight{};
};

GaussRule make_gauss_rule(int order) {
  GaussRule rule;
  rule.order = order;
  for (int k = 0; k < order; ++k) {
    double x = std::cos(kPi * (k + 0.75) / (order + 0.5));  // Tricomi's first guess
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0;
      double p1 = x;
      for (int n = 2; n <= order; ++n) {
        const double p2 = ((2.0 * n - 1.0) * x * p1 - (n - 1.0) * p0) / n;
        p0 = p1;
        p1 = p2;
      }
      dp = order * (x * p1 - p0) / (x * x - 1.0);
      const double step = p1 / dp;
      x -= step;
      if (std::abs(step) < 1e-17) break;
    }
    rule.node[k] = x;
    rule.weight[k] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return rule;
}

const GaussRule& gauss_rule(int order) {
  static const std::array<GaussRule, kMaxGaussOrder + 1> rules = [] {
    std::array<GaussRule, kMaxGaussOrder + 1> all{};
    for (int n = 1; n <= kMaxGaussOrder; ++n) all[n] = make_gauss_rule(n);
    return all;
  }();
  return rules[std::clamp(order, 1, kMaxGaussOrder)];
}

// k(r) = 2 sin²(πr/2)/r² and h(r) = (π/2 − sin(2πr)/(4r))/r² from one sincos.
struct Radial {
  double k;
  double h;
};

Radial radial(double r2) {
  const double r = std::sqrt(r2);
  const double s = std::sin(0.5 * kPi * r);
  const double c = std::cos(0.5 * kPi * r);
  Radial out;
  const double s_over_r = r > 0.0 ? s / r : 0.5 * kPi;
  out.k = 2.0 * s_over_r * s_over_r;
  const double x = 2.0 * kPi * r;
  if (x < 0.5) {
    // Why: h = 2π³ (1 − sin x / x)/x², x = 2πr, cancels catastrophically near the centre; use
    // its series Σ (−1)^m x^{2m}/(2m+3)! (next term < 2e-16 relative for x < 0.5).
    const double x2 = x * x;
    const double series =
        1.0 / 6.0 +
        x2 * (-1.0 / 120.0 +
              x2 * (1.0 / 5040.0 +
                    x2 * (-1.0 / 362880.0 +
                          x2 * (1.0 / 39916800.0 +
                                x2 * (-1.0 / 6227020800.0 + x2 / 1307674368000.0)))));
    out.h = 2.0 * kPi * kPi * kPi * series;
  } else {
    const double sin_2pi_r = 4.0 * s * c * (1.0 - 2.0 * s * s);  // sin 2πr = 2 sin πr cos πr
    out.h = (0.5 * kPi - sin_2pi_r / (4.0 * r)) / r2;
  }
  return out;
}

// Flux of the Ω and up fields through the chord-clipped part of the vertical line u = c,
// v ∈ [v0, v1], outward normal (+1, 0).
Moments vertical_flux(double c, double v0, double v1, const GaussRule& rule) {
  Moments m;
  if (c == 0.0 || std::abs(c) >= 1.0) return m;
  const double w = std::sqrt((1.0 - c) * (1.0 + c));
  const double a = std::max(v0, -w);
  const double b = std::min(v1, w);
  if (b <= a) return m;
  const double mid = 0.5 * (a + b);
  const double half = 0.5 * (b - a);
  double sum_k = 0.0;
  double sum_hv = 0.0;
  for (int q = 0; q < rule.order; ++q) {
    const double v = mid + half * rule.node[q];
    const Radial f = radial(c * c + v * v);
    sum_k += rule.weight[q] * f.k;
    sum_hv += rule.weight[q] * f.h * v;
  }
  m.omega = c * half * sum_k;
  m.up = c * half * sum_hv;
  return m;
}

// Flux through the chord-clipped part of the horizontal line v = c, u ∈ [u0, u1], outward
// normal (0, +1).
Moments horizontal_flux(double c, double u0, double u1, const GaussRule& rule) {
  Moments m;
  if (c == 0.0 || std::abs(c) >= 1.0) return m;
  const double w = std::sqrt((1.0 - c) * (1.0 + c));
  const double a = std::max(u0, -w);
  const double b = std::min(u1, w);
  if (b <= a) return m;
  const double mid = 0.5 * (a + b);
  const double half = 0.5 * (b - a);
  double sum_k = 0.0;
  double sum_h = 0.0;
  for (int q = 0; q < rule.order; ++q) {
    const double u = mid + half * rule.node[q];
    const Radial f = radial(u * u + c * c);
    sum_k += rule.weight[q] * f.k;
    sum_h += rule.weight[q] * f.h;
  }
  m.omega = c * half * sum_k;
  m.up = c * c * half * sum_h;
  return m;
}

// A point where the rim crosses the rectangle's boundary, by its polar angle.
struct RimPoint {
  double angle;
  double u;  // = cos(angle)
};

bool inside(double u, double v, double u0, double u1, double v0, double v1) {
  return u >= u0 && u <= u1 && v >= v0 && v <= v1;
}

// Why: a corner lying on the rim (e.g. (3/5, 4/5) for N = 5) must be found from at least one
// of its two edges despite rounding; a point found twice only makes an empty arc.
constexpr double kRimSlack = 1e-12;

// Flux through the arcs of the rim r = 1 lying inside the rectangle.
Moments rim_flux(double u0, double u1, double v0, double v1) {
  Moments m;
  std::array<RimPoint, 8> points{};
  int count = 0;
  const auto add = [&](double u, double v) { points[count++] = {std::atan2(v, u), u}; };
  for (double c : {u0, u1}) {
    if (std::abs(c) > 1.0) continue;
    const double w = std::sqrt((1.0 - c) * (1.0 + c));
    for (double v : {w, -w}) {
      if (v >= v0 - kRimSlack && v <= v1 + kRimSlack) add(c, v);
    }
  }
  for (double c : {v0, v1}) {
    if (std::abs(c) > 1.0) continue;
    const double w = std::sqrt((1.0 - c) * (1.0 + c));
    for (double u : {w, -w}) {
      if (u >= u0 - kRimSlack && u <= u1 + kRimSlack) add(u, c);
    }
  }
  if (count == 0) {
    // The rim misses the boundary: it lies wholly inside (only a rectangle containing the
    // disc) or wholly outside.
    if (inside(1.0, 0.0, u0, u1, v0, v1)) m.omega = 2.0 * 2.0 * kPi;
    return m;
  }
  // Insertion sort by angle: at most eight points (std::sort here trips GCC 12's
  // -Warray-bounds).
  for (int k = 1; k < count; ++k) {
    const RimPoint p = points[k];
    int at = k;
    for (; at > 0 && points[at - 1].angle > p.angle; --at) points[at] = points[at - 1];
    points[at] = p;
  }
  for (int k = 0; k < count; ++k) {
    const RimPoint& from = points[k];
    RimPoint to = points[(k + 1) % count];
    if (k + 1 == count) to.angle += 2.0 * kPi;
    const double span = to.angle - from.angle;
    if (span <= 0.0) continue;
    const double mid = from.angle + 0.5 * span;
    if (!inside(std::cos(mid), std::sin(mid), u0, u1, v0, v1)) continue;
    m.omega += 2.0 * span;
    m.up += 0.5 * kPi * (from.u - to.u);
  }
  return m;
}

// Outward flux of a pixel from its four sides and its rim arcs (one association order for
// the per-pixel and the per-row paths, so both give the same bits).
Moments pixel_flux(const Moments& right, const Moments& left, const Moments& top,
                   const Moments& bottom, const Moments& rim) {
  Moments m;
  m.omega = std::max(0.0, (right.omega - left.omega) + (top.omega - bottom.omega) + rim.omega);
  m.up = std::max(0.0, (right.up - left.up) + (top.up - bottom.up) + rim.up);
  return m;
}

}  // namespace

int angular_gauss_order(int size) {
  // Why: on an edge of length ℓ = 2/N the integrands are entire with derivatives growing like
  // π^m, so the n-node error is about (π/N)^{2n}/(2n)! relative: ≲ 1e-16 for n = 3 once
  // N ≥ 1024, n = 4 for N ≥ 64, n = 6 for N ≥ 16, and n = 12 below (N = 1 has only rim arcs).
  if (size >= 1024) return 3;
  if (size >= 64) return 4;
  if (size >= 16) return 6;
  return 12;
}

Moments angular_upper_moments(double u0, double u1, double v0, double v1, int gauss_order) {
  const GaussRule& rule = gauss_rule(gauss_order);
  return pixel_flux(vertical_flux(u1, v0, v1, rule), vertical_flux(u0, v0, v1, rule),
                    horizontal_flux(v1, u0, u1, rule), horizontal_flux(v0, u0, u1, rule),
                    rim_flux(u0, u1, v0, v1));
}

void angular_upper_row(int size, double v0, double v1, int gauss_order, Moments* out) {
  const GaussRule& rule = gauss_rule(gauss_order);
  const double n = size;
  // Why: neighbouring pixels share their vertical sides, so each is integrated once.
  Moments left = vertical_flux(-1.0, v0, v1, rule);
  for (int i = 0; i < size; ++i) {
    const double u0 = (2.0 * i - n) / n;
    const double u1 = (2.0 * i + 2.0 - n) / n;
    const Moments right = vertical_flux(u1, v0, v1, rule);
    const double cu = std::clamp(0.0, u0, u1);
    if (cu * cu + v0 * v0 >= 1.0) {
      out[i] = Moments{};  // outside the disc
    } else {
      out[i] = pixel_flux(right, left, horizontal_flux(v1, u0, u1, rule),
                          horizontal_flux(v0, u0, u1, rule), rim_flux(u0, u1, v0, v1));
    }
    left = right;
  }
}

}  // namespace probe::layout_detail
