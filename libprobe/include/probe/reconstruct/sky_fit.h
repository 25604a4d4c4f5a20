// Fitting the CIE general sky (a, b, c, d, e and the zenith luminance) to a probe's visible sky
// with Ceres and a robust loss, and choosing the best of the 15 standard types by the same cost.
// Invariant: residuals are ln(model) − ln(map), so the loss scale is a relative luminance error.
#pragma once

#include "probe/reconstruct/sky_samples.h"
#include "probe/sky/sky_model.h"

#include <string>
#include <vector>

namespace probe {

enum class RobustLoss { kCauchy, kHuber };
RobustLoss parse_robust_loss(const std::string& text);  // cauchy, huber; UsageError otherwise

struct SkyFitOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 0.02;  // in ln units: about 2 % luminance error
  int max_iterations = 200;
};

// Physical ranges of the CIE S 011/E:2003 Table 1 (docs/formulas.md §1.2), the fit's bounds.
struct CieBounds {
  static constexpr double kAMin = -1.0, kAMax = 4.0;
  static constexpr double kBMin = -1.0, kBMax = -0.15;
  static constexpr double kCMin = 0.0, kCMax = 24.0;
  static constexpr double kDMin = -3.0, kDMax = -1.0;
  static constexpr double kEMin = 0.0, kEMax = 0.45;
};

struct SkyFitResult {
  SkyCoefficients coefficients;  // fitted a…e (or the standard type's)
  int standard_type = 0;         // fit-type: the type chosen; fit: 0
  double zenith_nits = 0.0;      // fitted zenith luminance (cd/m², at the probe's K)
  int samples = 0;
  double cost = 0.0;             // the robust cost Σ ρ(r²)/2 at the solution
  double rms_inlier = 0.0;       // RMS of ln residuals over the inliers
  double median_abs_residual = 0.0;
  double outlier_fraction = 0.0; // |residual| > loss scale
  int nearest_type = 0;          // nearest of the 15 standard types (nearest_standard_type)
  double nearest_type_rms = 0.0;
  std::string report;            // Ceres' BriefReport of the final solve
};

// Fits the CIE general sky to the samples for the sun `sun` (world, above the horizon), starting
// from the best standard types. Throws DataError when there are fewer than 50 samples or Ceres
// gives no usable solution, naming why.
SkyFitResult fit_cie_sky(const std::vector<SkySample>& samples, const Vec3& sun, const SkyFitOptions& options);
// The best of the 15 standard types, each with its own best zenith luminance, by the same cost.
SkyFitResult fit_standard_type(const std::vector<SkySample>& samples, const Vec3& sun,
                               const SkyFitOptions& options);
// The standard type whose distribution is nearest to coefficients' for this sun: the smallest
// RMS of ln(L/L_z ratio) over the upper hemisphere (2,000 directions) after the best common
// scale. rms receives it.
int nearest_standard_type(const SkyCoefficients& coefficients, const Vec3& sun, double* rms = nullptr);

}  // namespace probe
