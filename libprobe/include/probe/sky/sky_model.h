// Relative sky luminance distributions L/L_z (CIE S 011 general skies, CIE 1973 clear, IES
// partly cloudy, CIE overcast, Radiance intermediate, Perez all-weather) for one sun direction.
// Invariant: every model is 1 at the zenith, ≥ 0 everywhere, and 0 below the horizon.
#pragma once

#include "probe/core/layout.h"
#include "probe/sky/sky_spec.h"

namespace probe {

// World direction (docs/conventions.md: +Y up, map azimuth clockwise from −Z seen from above) of
// elevation and map azimuth in radians: (sin φ cos e, sin e, −cos φ cos e).
Vec3 sky_direction(double elevation_rad, double azimuth_rad);

// One distribution for one sun. A small immutable value, safe to share between threads.
class SkyModel {
 public:
  // sun_direction: world frame, need not be unit, must have y ≥ 0 (sun at or above the
  // horizon; the models are not defined below it). Throws UsageError otherwise, or when the
  // coefficients give no positive zenith luminance while some of the sky is positive (custom
  // CIE coefficients; Perez outside its fitted range: bin 4 at Δ ≳ 0.56 with the sun within
  // about 8° of the zenith, bin 6 at Δ ≲ 0.06 with a low sun).
  SkyModel(const SkySpec& spec, const Vec3& sun_direction);

  const SkySpec& spec() const { return spec_; }
  const Vec3& sun_direction() const { return sun_; }  // unit
  // The coefficients in use: the CIE or Perez a…e (Perez after gendaylit's clamps); the
  // equivalent gradation/indicatrix constants for the 1973 clear and IES partly cloudy skies;
  // zero for the overcast and intermediate skies.
  const SkyCoefficients& coefficients() const { return coefficients_; }
  // True for a Perez sky whose distribution is ≤ 0 everywhere (bin 6 at Δ ≲ 0.06 with a high
  // sun), which is then made uniform, as Radiance gendaymtx does.
  bool made_uniform() const { return made_uniform_; }

  // L/L_z in the world direction dir (unit length, not checked). 0 for dir.y < 0; on the
  // horizon (dir.y = 0) the limit, as in tests/data/reference/sky_reference_values.tsv.
  // The per-pixel path: at most one acos and two exp, 11–23 ns a call (intermediate sky 37 ns;
  // -O2, Xeon).
  double relative_luminance(const Vec3& dir) const;
  // The same from the cosine of the element's zenith angle and its angle to the sun (radians).
  double relative_luminance(double cos_zenith, double gamma_rad) const;

  // E_h/L_z = ∫ (L/L_z) cos Z dΩ over the upper hemisphere (sr), sun disk excluded: multiply
  // by L_z (cd/m²) for the sky's horizontal illuminance (lx). Adaptive quadrature accurate to
  // better than 1e-10 relative; costs 0.1–4 ms, so keep the value when you need it often.
  double horizontal_factor_sr() const;
  // ∫ (L/L_z) dΩ over the upper hemisphere (sr); divide by 2π for the mean of L/L_z.
  double luminance_integral_sr() const;

  // Zenith luminance (cd/m²) whose sky gives horizontal illuminance sky_horizontal_lux, and
  // back. Each computes horizontal_factor_sr().
  double zenith_for_horizontal(double sky_horizontal_lux) const;
  double horizontal_for_zenith(double zenith_luminance_nits) const;

 private:
  // L/L_z from μ = cos Z ≥ 0 and the angle γ to the sun with its cosine.
  double evaluate(double mu, double cos_g, double gamma) const;
  double hemisphere_integral(bool cosine_weighted) const;
  bool nowhere_positive() const;

  SkySpec spec_;
  SkyKind kind_;
  Vec3 sun_;
  double sun_zenith_ = 0;
  SkyCoefficients coefficients_;
  // Every kind but the intermediate sky is scale · (f0 + c e^{dγ} + e cos²γ) ·
  // (g0 + g1 μ + a e^{b / max(μ, mu_floor)}), μ = cos Z.
  double f0_ = 1, c_ = 0, d_ = 0, e_ = 0;
  double g0_ = 1, g1_ = 0, a_ = 0, b_ = 0, mu_floor_ = 0;
  double scale_ = 1;  // 1 / (unnormalised value at the zenith)
  bool made_uniform_ = false;
  // Intermediate sky: sin(4.396 − 2.6 Z_s) and (1.562 − Z_s) (skybright.cal).
  double int_sin_ = 0, int_zs_ = 0;
};

}  // namespace probe
