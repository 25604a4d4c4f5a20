// Sky luminance distributions: the constants of each kind and the per-direction evaluation.
// Formulas: CIE S 011/E:2003, the classic skies and Perez et al. 1993 (docs/formulas.md §1, §2,
// §5).
#include "probe/sky/sky_model.h"

#include "probe/core/error.h"
#include "probe/sky/perez_sky.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace probe {

namespace {

double clamp_unit(double x) { return x < -1.0 ? -1.0 : (x > 1.0 ? 1.0 : x); }

}  // namespace

Vec3 sky_direction(double elevation_rad, double azimuth_rad) {
  const double ce = std::cos(elevation_rad);
  return Vec3(std::sin(azimuth_rad) * ce, std::sin(elevation_rad), -std::cos(azimuth_rad) * ce);
}

SkyModel::SkyModel(const SkySpec& spec, const Vec3& sun_direction) : spec_(spec), kind_(spec.kind) {
  const double len = sun_direction.length();
  if (!(len > 0) || !std::isfinite(len) || sun_direction.y < 0) {
    throw UsageError("sky model " + spec.name() +
                     ": the sun must be at or above the horizon (direction with y >= 0)");
  }
  sun_ = sun_direction / len;
  sun_zenith_ = std::acos(clamp_unit(sun_.y));
  // Why: with a tiny positive floor, e^{b/μ} is exactly e^{-∞} = 0 on the horizon for b < 0
  // and e^0 = 1 for b = 0, the limits of the formulas, without a branch per pixel.
  mu_floor_ = std::numeric_limits<double>::min();
  switch (kind_) {
    case SkyKind::kCieGeneral: {
      // Source: CIE S 011/E:2003 (docs/formulas.md §1.1): f(γ) = 1 + c[e^{dγ} − e^{dπ/2}] + e
      // cos²γ, φ(Z) = 1 + a e^{b/cos Z}.
      const SkyCoefficients& k = spec.cie;
      coefficients_ = k;
      f0_ = 1.0 - k.c * std::exp(k.d * kPi / 2);
      c_ = k.c, d_ = k.d, e_ = k.e, g0_ = 1.0, a_ = k.a, b_ = k.b;
      break;
    }
    case SkyKind::kCie1973Clear:
      // Source: Kittler 1967 / CIE 1973, Radiance skybright.cal sunnysky:
      // (0.91 + 10 e^{−3γ} + 0.45 cos²γ)(1 − e^{−0.32/cos Z}), without Radiance's clamp.
      f0_ = 0.91, c_ = 10.0, d_ = -3.0, e_ = 0.45, g0_ = 1.0, a_ = -1.0, b_ = -0.32;
      coefficients_ = {a_, b_, c_, d_, e_};
      break;
    case SkyKind::kIesPartlyCloudy:
      // Source: IES RP-21-1984: (0.526 + 5 e^{−1.5γ})(1 − e^{−0.80/cos Z}).
      f0_ = 0.526, c_ = 5.0, d_ = -1.5, e_ = 0.0, g0_ = 1.0, a_ = -1.0, b_ = -0.80;
      coefficients_ = {a_, b_, c_, d_, e_};
      break;
    case SkyKind::kCieOvercast:
      // Source: Moon & Spencer 1942 (CIE 1955 overcast): (1 + 2 cos Z)/3.
      g0_ = 1.0, g1_ = 2.0;
      break;
    case SkyKind::kRadianceIntermediate:
      // Source: Radiance skybright.cal intersky (docs/formulas.md §2); its constant factors
      // A2/A4 and 1/2.326 cancel in L/L_z.
      int_sin_ = std::sin(4.396 - 2.6 * sun_zenith_);
      int_zs_ = 1.562 - sun_zenith_;
      break;
    case SkyKind::kPerez: {
      // Source: Perez et al. 1993 eq. 1: [1 + a e^{b/cos Z}][1 + c e^{dγ} + e cos²γ].
      const SkyCoefficients k = perez_coefficients(spec.perez_epsilon, spec.perez_delta, sun_zenith_);
      coefficients_ = k;
      f0_ = 1.0, c_ = k.c, d_ = k.d, e_ = k.e, g0_ = 1.0, a_ = k.a, b_ = k.b;
      // Why: Radiance perezlum.cal evaluates the gradation at cos Z = 0.01 below that height,
      // which keeps it finite where b > 0 (possible in bin 6 at small Δ).
      mu_floor_ = 0.01;
      break;
    }
  }
  scale_ = 1.0;
  const double zenith = evaluate(1.0, sun_.y, sun_zenith_);
  if (kind_ == SkyKind::kPerez && !(zenith > 0) && nowhere_positive()) {
    // Why: gendaymtx.c ComputeSky: "Check for zero sky -- make uniform in that case". It
    // happens in bin 6 for Δ ≲ 0.06, where 1 + a e^{b/cos Z} < 0 over the whole sky.
    f0_ = 1, c_ = 0, e_ = 0, g0_ = 1, g1_ = 0, a_ = 0;
    made_uniform_ = true;
    return;
  }
  if (!(zenith > 0) || !std::isfinite(zenith)) {
    throw UsageError("sky model " + spec.name() + " has no positive zenith luminance for this sun" +
                     (kind_ == SkyKind::kPerez ? " (the Perez fit is negative there)" : ""));
  }
  scale_ = 1.0 / zenith;
}

bool SkyModel::nowhere_positive() const {
  // A 1° grid over the hemisphere: the zero skies of the Perez fit are negative everywhere by
  // a wide margin, not in slivers.
  for (int alt = 0; alt <= 90; ++alt) {
    for (int az = 0; az < 360; ++az) {
      if (relative_luminance(sky_direction(alt * kPi / 180, az * kPi / 180)) > 0) return false;
    }
  }
  return true;
}

double SkyModel::evaluate(double mu, double cos_g, double gamma) const {
  if (kind_ == SkyKind::kRadianceIntermediate) {
    // Source: skybright.cal intersky, η = zenith angle of the element, z_t = solar zenith:
    // [(1.35 sin(5.631 − 3.59η) + 3.12) sin(4.396 − 2.6 z_t) + 6.37 − η]
    //   · exp(−0.563 γ [(2.629 − η)(1.562 − z_t) + 0.812]).
    const double eta = std::acos(mu);
    const double grad = (1.35 * std::sin(5.631 - 3.59 * eta) + 3.12) * int_sin_ + 6.37 - eta;
    const double ind = std::exp(-0.563 * gamma * ((2.629 - eta) * int_zs_ + 0.812));
    return std::max(0.0, scale_ * grad * ind);
  }
  // The branches skip terms a model does not have (c = 0: no circumsolar peak; a = 0: no
  // exponential gradation); they go the same way for every pixel of a map.
  const double f = f0_ + (c_ != 0.0 ? c_ * std::exp(d_ * gamma) : 0.0) + e_ * cos_g * cos_g;
  const double phi = g0_ + g1_ * mu + (a_ != 0.0 ? a_ * std::exp(b_ / std::max(mu, mu_floor_)) : 0.0);
  // Why: Perez coefficients can make the product negative near the horizon; gendaymtx.c
  // CalcSkyPatchLumin clamps patch luminances at 0, and so do we.
  return std::max(0.0, scale_ * f * phi);
}

double SkyModel::relative_luminance(const Vec3& dir) const {
  if (dir.y < 0.0) return 0.0;
  const double cos_g = clamp_unit(dir.x * sun_.x + dir.y * sun_.y + dir.z * sun_.z);
  // γ itself is needed only by the e^{dγ} term and the intermediate sky.
  const bool need_gamma = c_ != 0.0 || kind_ == SkyKind::kRadianceIntermediate;
  return evaluate(dir.y, cos_g, need_gamma ? std::acos(cos_g) : 0.0);
}

double SkyModel::relative_luminance(double cos_zenith, double gamma_rad) const {
  if (cos_zenith < 0.0) return 0.0;
  return evaluate(std::min(cos_zenith, 1.0), std::cos(gamma_rad), gamma_rad);
}

double SkyModel::horizontal_factor_sr() const { return hemisphere_integral(true); }

double SkyModel::luminance_integral_sr() const { return hemisphere_integral(false); }

double SkyModel::zenith_for_horizontal(double sky_horizontal_lux) const {
  return sky_horizontal_lux / horizontal_factor_sr();
}

double SkyModel::horizontal_for_zenith(double zenith_luminance_nits) const {
  return zenith_luminance_nits * horizontal_factor_sr();
}

}  // namespace probe
