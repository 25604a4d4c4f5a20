// Exact hemisphere integrals of a sky distribution: E_h/L_z = ∫ (L/L_z) cos Z dΩ and ∫ (L/L_z) dΩ.
//
// Why this coordinate system: the indicatrix e^{dγ} has a cone point at the sun, which spoils any
// quadrature in (Z, azimuth). In polar coordinates around the sun (γ, ψ) it is smooth in γ, and
// the upper hemisphere is γ ∈ [0, π/2 + Z_s], ψ ∈ [−ψ_max(γ), ψ_max(γ)] with
// cos Z = cos γ cos Z_s + sin γ sin Z_s cos ψ ≥ 0. Every model depends on ψ only through cos Z, so
// the ψ range folds to [0, ψ_max] (×2). The remaining kinks sit at known γ: the circle of radius γ
// first touches the horizon at γ = α = π/2 − Z_s, and passes the zenith (a cone point of the
// intermediate sky's η) at γ = Z_s. Adaptive Gauss–Kronrod (7/15) on each piece in γ, and again
// in ψ, converges to better than 1e-12 relative in 10⁴–10⁵ evaluations.
#include "probe/sky/sky_model.h"
#include "probe/core/math.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace probe {

namespace {

// Source: QUADPACK qk15 (Piessens et al. 1983): Kronrod nodes and weights on [−1, 1], and the
// embedded 7-point Gauss weights for the odd-indexed nodes.
constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

constexpr int kMaxDepth = 40;

// One 15-point Kronrod estimate of ∫_a^b f and |Kronrod − Gauss| as its error bound.
template <class F>
double gauss_kronrod(const F& f, double a, double b, double* error) {
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (a + b);
  const double fc = f(mid);
  double kronrod = kWgk[7] * fc;
  double gauss = kWg[3] * fc;
  for (int i = 0; i < 7; ++i) {
    const double dx = half * kXgk[static_cast<std::size_t>(i)];
    const double sum = f(mid - dx) + f(mid + dx);
    kronrod += kWgk[static_cast<std::size_t>(i)] * sum;
    if (i % 2 == 1) gauss += kWg[static_cast<std::size_t>(i / 2)] * sum;
  }
  *error = std::abs((kronrod - gauss) * half);
  return kronrod * half;
}

// Recursive bisection until each piece's error bound is within its share of tol.
template <class F>
double adaptive(const F& f, double a, double b, double tol, int depth = kMaxDepth) {
  double error = 0;
  const double estimate = gauss_kronrod(f, a, b, &error);
  if (error <= tol || depth == 0) return estimate;
  const double mid = 0.5 * (a + b);
  return adaptive(f, a, mid, 0.5 * tol, depth - 1) + adaptive(f, mid, b, 0.5 * tol, depth - 1);
}

// Half-width in ψ of the part of the circle of radius γ around the sun that lies above the
// horizon: cos γ cos Z_s + sin γ sin Z_s cos ψ ≥ 0 for |ψ| ≤ ψ_max.
double psi_max(double cos_g, double sin_g, double cos_zs, double sin_zs) {
  const double num = -cos_g * cos_zs;
  const double den = sin_g * sin_zs;
  if (num <= -den) return kPi;  // the whole circle is above the horizon
  if (num >= den) return 0.0;   // none of it is
  return std::acos(num / den);
}

}  // namespace

double SkyModel::hemisphere_integral(bool cosine_weighted) const {
  const double cos_zs = sun_.y;
  const double sin_zs = std::sqrt(std::max(0.0, 1.0 - cos_zs * cos_zs));
  const double zs = sun_zenith_;

  // ∫ over ψ ∈ [0, ψ_max] of L·(cos Z or 1) on the circle of radius γ, times 2 sin γ.
  auto ring = [&](double gamma, double tol) {
    const double cos_g = std::cos(gamma);
    const double sin_g = std::sin(gamma);
    const double top = psi_max(cos_g, sin_g, cos_zs, sin_zs);
    if (top <= 0.0 || sin_g <= 0.0) return 0.0;
    auto f = [&](double psi) {
      const double mu = std::clamp(cos_g * cos_zs + sin_g * sin_zs * std::cos(psi), 0.0, 1.0);
      const double l = evaluate(mu, cos_g, gamma);
      return cosine_weighted ? l * mu : l;
    };
    double unused_error = 0;
    const double inner = tol > 0 ? adaptive(f, 0.0, top, tol) : gauss_kronrod(f, 0.0, top, &unused_error);
    return 2.0 * sin_g * inner;
  };

  // Pieces in γ split where the integrand has kinks (see the file comment).
  std::vector<double> edges = {0.0, kPi / 2 + zs, kPi / 2 - zs, zs};
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end(),
                          [](double x, double y) { return std::abs(x - y) < 1e-12; }),
              edges.end());

  auto integrate = [&](double outer_tol, double inner_tol) {
    double total = 0;
    for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
      const double lo = edges[i], hi = std::min(edges[i + 1], kPi);
      if (hi <= lo) continue;
      auto g = [&](double gamma) { return ring(gamma, inner_tol); };
      double unused_error = 0;
      total += outer_tol > 0 ? adaptive(g, lo, hi, outer_tol / static_cast<double>(edges.size()))
                             : gauss_kronrod(g, lo, hi, &unused_error);
    }
    return total;
  };

  // A coarse pass (one Kronrod rule per piece) for the scale, then tolerances relative to it.
  // Why these: an inner error δ becomes at most 2π δ outside, so the inner pass is held 100×
  // tighter than the outer; and |Kronrod − Gauss| overestimates the Kronrod error by orders of
  // magnitude on these smooth pieces: at 1e-9 the results agree with a 1e-14 run to 1e-14
  // (CIE types 1, 5, 8, 12, 15 at 0…90°), in 0.1–4 ms.
  const double scale = std::max(std::abs(integrate(0.0, 0.0)), 1e-300);
  return integrate(1e-9 * scale, 1e-11 * scale);
}

}  // namespace probe
