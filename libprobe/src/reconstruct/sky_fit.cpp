// CIE general sky fitted with Ceres (probe/reconstruct/sky_fit.h). Formula: CIE S 011/E:2003
// (docs/formulas.md §1).
#include "probe/reconstruct/sky_fit.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace probe {

namespace {

// One sample's geometry, fixed during the fit.
struct SampleGeometry {
  double mu = 1;       // cos Z of the sample
  double gamma = 0;    // angle to the sun (rad)
  double cos2g = 1;    // cos² γ
  double log_obs = 0;  // ln of the map's luminance
};

// ln L(a…e, ln L_z) − ln L_map for one sample. L/L_z = f(γ) φ(Z) / (f(Z_s) φ(0)) (docs/formulas.md
// §1.1).
struct CieLogResidual {
  CieLogResidual(const SampleGeometry& g, double zs) : g_(g), zs_(zs), cos2zs_(std::cos(zs) * std::cos(zs)) {}
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::exp;
    using std::log;
    const T& a = p[0];
    const T& b = p[1];
    const T& c = p[2];
    const T& d = p[3];
    const T& e = p[4];
    const T& log_lz = p[5];
    const T phi = T(1.0) + a * exp(b / T(g_.mu));
    const T phi0 = T(1.0) + a * exp(b);
    const T half = exp(d * T(kPi / 2.0));
    const T f = T(1.0) + c * (exp(d * T(g_.gamma)) - half) + e * T(g_.cos2g);
    const T fzs = T(1.0) + c * (exp(d * T(zs_)) - half) + e * T(cos2zs_);
    const T rel = f * phi / (fzs * phi0);
    // Why refuse: a negative indicatrix (large c with d near −1) is outside the model; Ceres
    // rejects the step and shrinks its trust region.
    if (!(rel > T(0.0))) return false;
    r[0] = log(rel) + log_lz - T(g_.log_obs);
    return true;
  }
  SampleGeometry g_;
  double zs_, cos2zs_;
};

// ln(L_z · rel) − ln L_map for a fixed distribution: only the scale is free.
struct ScaleLogResidual {
  explicit ScaleLogResidual(double log_rel_minus_obs) : k_(log_rel_minus_obs) {}
  template <typename T>
  bool operator()(const T* log_lz, T* r) const {
    r[0] = log_lz[0] + T(k_);
    return true;
  }
  double k_;
};

ceres::LossFunction* make_loss(const SkyFitOptions& o) {
  if (o.loss == RobustLoss::kHuber) return new ceres::HuberLoss(o.loss_scale);
  return new ceres::CauchyLoss(o.loss_scale);
}

void check_inputs(const std::vector<SkySample>& samples, const Vec3& sun, const SkyFitOptions& o) {
  if (!(o.loss_scale > 0.0) || !std::isfinite(o.loss_scale)) throw UsageError("--loss-scale must be positive");
  if (!(sun.y >= 0.0)) throw DataError("", "the sun is below the horizon: no sky to fit");
  if (samples.size() < 50)
    throw DataError("", "only " + std::to_string(samples.size()) +
                            " visible sky samples to fit the sky to (50 needed): too much of the sky is hidden "
                            "or masked");
}

std::vector<SampleGeometry> geometry(const std::vector<SkySample>& samples, const Vec3& sun) {
  std::vector<SampleGeometry> g;
  g.reserve(samples.size());
  const Vec3 s = sun.normalized();
  for (const auto& x : samples) {
    if (!(x.nits > 0.0)) continue;  // black pixels are no sky (ln undefined)
    SampleGeometry q;
    q.mu = std::max(x.direction.y, 1e-3);
    const double cg = std::clamp(x.direction.dot(s), -1.0, 1.0);
    q.gamma = std::acos(cg);
    q.cos2g = cg * cg;
    q.log_obs = std::log(x.nits);
    g.push_back(q);
  }
  return g;
}

// The statistics of a solution's residuals.
void residual_stats(const std::vector<double>& r, const SkyFitOptions& o, SkyFitResult* out) {
  std::vector<double> abs_r;
  double inl = 0;
  int n_in = 0, n_out = 0;
  for (double v : r) {
    abs_r.push_back(std::abs(v));
    if (std::abs(v) > o.loss_scale) ++n_out;
    else inl += v * v, ++n_in;
  }
  out->samples = static_cast<int>(r.size());
  out->outlier_fraction = r.empty() ? 0.0 : static_cast<double>(n_out) / r.size();
  out->rms_inlier = n_in ? std::sqrt(inl / n_in) : 0.0;
  if (!abs_r.empty()) {
    std::nth_element(abs_r.begin(), abs_r.begin() + abs_r.size() / 2, abs_r.end());
    out->median_abs_residual = abs_r[abs_r.size() / 2];
  }
}

double robust_cost(const std::vector<double>& r, const SkyFitOptions& o) {
  std::unique_ptr<ceres::LossFunction> loss(make_loss(o));
  double sum = 0;
  for (double v : r) {
    double rho[3];
    loss->Evaluate(v * v, rho);
    sum += 0.5 * rho[0];
  }
  return sum;
}

ceres::Solver::Options solver_options(int max_iterations) {
  ceres::Solver::Options s;
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  s.linear_solver_type = ceres::DENSE_QR;
  s.max_num_iterations = max_iterations;
  s.function_tolerance = 1e-12;
  s.gradient_tolerance = 1e-14;
  s.parameter_tolerance = 1e-12;
  s.num_threads = 1;
  return s;
}

// One fixed distribution's best scale under the robust loss.
SkyFitResult fit_scale(const SkyModel& model, const SkyFitOptions& o, const std::vector<SkySample>& samples) {
  std::vector<double> k;
  for (const auto& s : samples) {
    if (!(s.nits > 0.0)) continue;
    const double rel = model.relative_luminance(s.direction);
    k.push_back(std::log(std::max(rel, 1e-300)) - std::log(s.nits));
  }
  std::vector<double> neg(k.size());
  for (std::size_t n = 0; n < k.size(); ++n) neg[n] = -k[n];
  std::nth_element(neg.begin(), neg.begin() + neg.size() / 2, neg.end());
  double log_lz = neg[neg.size() / 2];  // the median: a robust start
  ceres::Problem problem;
  for (double v : k)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ScaleLogResidual, 1, 1>(new ScaleLogResidual(v)),
                             make_loss(o), &log_lz);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(o.max_iterations), &problem, &summary);
  SkyFitResult res;
  res.coefficients = model.coefficients();
  res.zenith_nits = std::exp(log_lz);
  std::vector<double> r(k.size());
  for (std::size_t n = 0; n < k.size(); ++n) r[n] = log_lz + k[n];
  res.cost = robust_cost(r, o);
  residual_stats(r, o, &res);
  res.report = summary.BriefReport();
  return res;
}

// The bounded robust solve of the six parameters from p (in place).
ceres::Solver::Summary solve_cie(const std::vector<SampleGeometry>& g, double zs, const SkyFitOptions& o, double* p) {
  ceres::Problem problem;
  for (const auto& q : g)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CieLogResidual, 1, 6>(new CieLogResidual(q, zs)),
                             make_loss(o), p);
  const double lo[5] = {CieBounds::kAMin, CieBounds::kBMin, CieBounds::kCMin, CieBounds::kDMin, CieBounds::kEMin};
  const double hi[5] = {CieBounds::kAMax, CieBounds::kBMax, CieBounds::kCMax, CieBounds::kDMax, CieBounds::kEMax};
  for (int k = 0; k < 5; ++k) {
    problem.SetParameterLowerBound(p, k, lo[k]);
    problem.SetParameterUpperBound(p, k, hi[k]);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(o.max_iterations), &problem, &summary);
  return summary;
}

// Residuals of every sample at p; a sample where the model is not positive gets a large one.
std::vector<double> cie_residuals(const std::vector<SampleGeometry>& g, double zs, const double* p) {
  std::vector<double> r;
  r.reserve(g.size());
  for (const auto& q : g) {
    double v = 0;
    CieLogResidual f(q, zs);
    r.push_back(f(p, &v) ? v : 10.0);
  }
  return r;
}
}  // namespace

RobustLoss parse_robust_loss(const std::string& text) {
  if (text == "cauchy") return RobustLoss::kCauchy;
  if (text == "huber") return RobustLoss::kHuber;
  throw UsageError("--loss must be cauchy or huber, not \"" + text + "\"");
}

SkyFitResult fit_standard_type(const std::vector<SkySample>& samples, const Vec3& sun, const SkyFitOptions& o) {
  check_inputs(samples, sun, o);
  const auto g = geometry(samples, sun);
  if (g.size() < 50) throw DataError("", "fewer than 50 sky samples brighter than black: no sky to fit");
  SkyFitResult best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int t = 1; t <= 15; ++t) {
    const SkyModel model(SkySpec::cie_standard(t), sun);
    SkyFitResult r = fit_scale(model, o, samples);
    r.standard_type = t;
    if (r.cost < best.cost) best = r;
  }
  best.nearest_type = best.standard_type;
  best.nearest_type_rms = 0.0;
  return best;
}

SkyFitResult fit_cie_sky(const std::vector<SkySample>& samples, const Vec3& sun, const SkyFitOptions& o) {
  check_inputs(samples, sun, o);
  const auto g = geometry(samples, sun);
  if (g.size() < 50) throw DataError("", "fewer than 50 sky samples brighter than black: no sky to fit");
  const Vec3 s = sun.normalized();
  const double zs = std::acos(std::clamp(s.y, -1.0, 1.0));
  // Why several starts: the gradation and indicatrix trade off against each other; starting
  // from the three best standard types avoids the local minima one start can fall into.
  std::vector<SkyFitResult> types;
  for (int t = 1; t <= 15; ++t) {
    SkyFitResult r = fit_scale(SkyModel(SkySpec::cie_standard(t), s), o, samples);
    r.standard_type = t;
    types.push_back(r);
  }
  std::sort(types.begin(), types.end(), [](const SkyFitResult& a, const SkyFitResult& b) { return a.cost < b.cost; });
  SkyFitResult best;
  best.cost = std::numeric_limits<double>::infinity();
  bool any_usable = false;
  std::string last_report;
  for (int start = 0; start < 3; ++start) {
    const SkyCoefficients& c0 = types[start].coefficients;
    // Why nudge a and c inside: the standard values sit on the bounds (a = −1, c = 0), where a
    // bounded solver starts with those directions blocked.
    double p[6] = {std::clamp(c0.a, CieBounds::kAMin + 0.01, CieBounds::kAMax - 0.01),
                   std::clamp(c0.b, CieBounds::kBMin + 0.01, CieBounds::kBMax - 0.01),
                   std::clamp(c0.c, CieBounds::kCMin + 0.01, CieBounds::kCMax - 0.01),
                   std::clamp(c0.d, CieBounds::kDMin + 0.01, CieBounds::kDMax - 0.01),
                   std::clamp(c0.e, CieBounds::kEMin + 0.005, CieBounds::kEMax - 0.005),
                   std::log(types[start].zenith_nits)};
    ceres::Solver::Summary summary = solve_cie(g, zs, o, p);
    last_report = summary.BriefReport();
    if (!summary.IsSolutionUsable()) continue;
    any_usable = true;
    std::vector<double> r = cie_residuals(g, zs, p);
    // Why refine on the inliers: a robust loss still pulls a little towards its outliers (Cauchy:
    // r/(1 + r²/s²) each, so 40 % occluders at ln ratio −0.3 bias the inliers by ~0.5 %); a second
    // solve on the residuals within 3 scales of the first solution removes that pull.
    std::vector<SampleGeometry> inliers;
    for (std::size_t n = 0; n < g.size() && n < r.size(); ++n)
      if (std::abs(r[n]) <= 3.0 * o.loss_scale) inliers.push_back(g[n]);
    if (inliers.size() >= 50) {
      double q[6];
      std::copy(p, p + 6, q);
      const ceres::Solver::Summary refined = solve_cie(inliers, zs, o, q);
      if (refined.IsSolutionUsable()) {
        std::copy(q, q + 6, p);
        summary = refined;
        r = cie_residuals(g, zs, p);
      }
    }
    const double cost = robust_cost(r, o);
    if (cost < best.cost) {
      best = SkyFitResult{};
      best.coefficients = {p[0], p[1], p[2], p[3], p[4]};
      best.zenith_nits = std::exp(p[5]);
      best.cost = cost;
      residual_stats(r, o, &best);
      best.report = summary.BriefReport();
    }
  }
  if (!any_usable) throw DataError("", "the CIE sky fit failed (Ceres: " + last_report + ")");
  best.nearest_type = nearest_standard_type(best.coefficients, s, &best.nearest_type_rms);
  return best;
}

int nearest_standard_type(const SkyCoefficients& coefficients, const Vec3& sun, double* rms) {
  const SkyModel fitted(SkySpec::cie_custom(coefficients), sun);
  const int n = 2000;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  std::vector<Vec3> dirs;
  for (int k = 0; k < n; ++k) {
    const double y = (k + 0.5) / n;
    const double r = std::sqrt(1.0 - y * y);
    dirs.emplace_back(r * std::cos(golden * k), y, r * std::sin(golden * k));
  }
  std::vector<double> lf;
  for (const auto& d : dirs) lf.push_back(std::log(std::max(fitted.relative_luminance(d), 1e-300)));
  int best = 1;
  double best_rms = std::numeric_limits<double>::infinity();
  for (int t = 1; t <= 15; ++t) {
    const SkyModel m(SkySpec::cie_standard(t), sun);
    std::vector<double> diff;
    double mean = 0;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      diff.push_back(std::log(std::max(m.relative_luminance(dirs[k]), 1e-300)) - lf[k]);
      mean += diff.back();
    }
    mean /= diff.size();
    double ss = 0;
    for (double v : diff) ss += (v - mean) * (v - mean);
    const double r = std::sqrt(ss / diff.size());
    if (r < best_rms) best_rms = r, best = t;
  }
  if (rms) *rms = best_rms;
  return best;
}

}  // namespace probe
