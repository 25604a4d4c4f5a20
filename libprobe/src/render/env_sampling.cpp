// Environment importance sampling (env_sampling.h).
#include "probe/render/env_sampling.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>

namespace probe {

namespace {

bool is_disc(LayoutKind k) { return k == LayoutKind::kMirrorBall || k == LayoutKind::kAngular; }

// Next uniform point of the unit square from a splitmix64 stream.
void retry_point(std::uint64_t* state, double* u3, double* u4) {
  auto next = [state] {
    std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  *u3 = next();
  *u4 = next();
}

}  // namespace

double layout_jacobian(const Layout& layout, int i, int j, double x, double y) {
  Vec3 d0;
  if (!layout.direction(x, y, &d0)) return 0.0;
  constexpr double h = 1e-3;
  auto partial = [&](bool along_x, Vec3* out) {
    // Strictly inside the pixel: its edges may be a cube face's, where direction() jumps.
    const double lo = (along_x ? i : j) + 1e-6, hi = lo + 1.0 - 2e-6, c = along_x ? x : y;
    double a = std::max(lo, c - h), b = std::min(hi, c + h);
    Vec3 da, db;
    bool oka = along_x ? layout.direction(a, y, &da) : layout.direction(x, a, &da);
    bool okb = along_x ? layout.direction(b, y, &db) : layout.direction(x, b, &db);
    if (!oka) { da = d0; a = c; }
    if (!okb) { db = d0; b = c; }
    if (b - a <= 0) return false;
    *out = (db - da) / (b - a);
    return true;
  };
  Vec3 dx, dy;
  if (!partial(true, &dx) || !partial(false, &dy)) return 0.0;
  return dx.cross(dy).length();
}

EnvSampler::EnvSampler(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                       double split_threshold)
    : layout_(layout), w_(layout.width()), h_(layout.height()) {
  if (img.width() != w_ || img.height() != h_)
    throw DataError("", "environment image is " + std::to_string(img.width()) + "x" + std::to_string(img.height()) +
                            " but its layout is " + std::to_string(w_) + "x" + std::to_string(h_));
  cond_.resize(static_cast<std::size_t>(w_) * h_);
  marginal_.assign(static_cast<std::size_t>(h_) + 1, 0.0);
  std::vector<double> omega(w_), row(w_);
  const float* r = img.plane(0);
  const float* g = img.plane(1);
  const float* b = img.plane(2);
  for (int j = 0; j < h_; ++j) {
    layout.row_weights(j, omega.data(), nullptr, nullptr);
    double sum = 0;
    const std::size_t o = static_cast<std::size_t>(j) * w_;
    for (int i = 0; i < w_; ++i) {
      const double y = weights[0] * r[o + i] + weights[1] * g[o + i] + weights[2] * b[o + i];
      double wgt = (std::isfinite(y) && y > 0) ? y * omega[i] : 0.0;
      if (wgt > 0 && y > split_threshold) {  // the bright part's
        bright_.push_back(o + i);
        bright_total_ += wgt;
        bright_cdf_.push_back(bright_total_);
        wgt = 0;
      }
      sum += wgt;
      row[i] = sum;
    }
    float* c = cond_.data() + o;
    if (sum > 0) {
      for (int i = 0; i < w_; ++i) c[i] = static_cast<float>(row[i] / sum);
    } else {
      for (int i = 0; i < w_; ++i) c[i] = static_cast<float>((i + 1.0) / w_);
    }
    c[w_ - 1] = 1.0f;
    marginal_[j + 1] = marginal_[j] + sum;
  }
  if (layout.kind() == LayoutKind::kLatLong) {
    band_z_.resize(static_cast<std::size_t>(h_) + 1);
    for (int j = 0; j <= h_; ++j) band_z_[j] = std::cos(kPi * j / h_);
  }
  total_ = marginal_[h_];
  if (total_ > 0)
    for (double& m : marginal_) m /= total_;
  marginal_[h_] = 1.0;
  for (double& c : bright_cdf_) c /= bright_total_;
  if (!bright_cdf_.empty()) bright_cdf_.back() = 1.0;
}

double bright_threshold(const Image& img, const Layout& layout, const std::array<double, 3>& weights) {
  // Ω and Y·Ω per 1/16-stop bin of log2 Y, from 2^-64 to 2^64 (brighter or dimmer pixels go
  // to the end bins).
  constexpr int kPerStop = 16, kLo = -64, kBins = 128 * kPerStop;
  std::vector<double> omega_of(kBins, 0.0), power_of(kBins, 0.0);
  std::vector<double> omega(layout.width());
  double power = 0, sphere = 0;
  for (int j = 0; j < layout.height(); ++j) {
    layout.row_weights(j, omega.data(), nullptr, nullptr);
    const std::size_t o = static_cast<std::size_t>(j) * layout.width();
    for (int i = 0; i < layout.width(); ++i) {
      sphere += omega[i];
      const double y = weights[0] * img.plane(0)[o + i] + weights[1] * img.plane(1)[o + i] +
                       weights[2] * img.plane(2)[o + i];
      if (!(std::isfinite(y) && y > 0) || !(omega[i] > 0)) continue;
      const int bin = std::clamp(static_cast<int>(std::floor((std::log2(y) - kLo) * kPerStop)), 0, kBins - 1);
      omega_of[bin] += omega[i];
      power_of[bin] += y * omega[i];
      power += y * omega[i];
    }
  }
  if (!(power > 0) || !(sphere > 0)) return HUGE_VAL;
  const double mean = power / sphere, max_omega = 1e-3 * sphere;
  double covered = 0, held = 0, threshold = HUGE_VAL;
  for (int bin = kBins - 1; bin > 0; --bin) {
    const double lower = std::exp2(kLo + static_cast<double>(bin) / kPerStop);  // the bin's lower edge
    if (lower < 16 * mean || covered + omega_of[bin] > max_omega) break;
    covered += omega_of[bin];
    held += power_of[bin];
    if (omega_of[bin] > 0) threshold = lower;
  }
  // The bins hold [lower, next lower): the part is Y ≥ threshold; EnvSampler takes Y > t, so
  // one ulp below.
  return held >= 0.1 * power ? std::nextafter(threshold, 0.0) : HUGE_VAL;
}

double EnvSampler::pixel_probability(int i, int j) const {
  if (i < 0 || j < 0 || i >= w_ || j >= h_) return 0.0;
  if (!bright_.empty()) {
    const std::uint64_t k = static_cast<std::uint64_t>(j) * w_ + i;
    const auto it = std::lower_bound(bright_.begin(), bright_.end(), k);
    if (it != bright_.end() && *it == k) {
      const std::size_t n = static_cast<std::size_t>(it - bright_.begin());
      return bright_cdf_[n] - (n > 0 ? bright_cdf_[n - 1] : 0.0);
    }
  }
  return rest_probability(i, j);
}

double EnvSampler::rest_probability(int i, int j) const {
  if (total_ <= 0) return 0.0;
  const float* c = cond_.data() + static_cast<std::size_t>(j) * w_;
  const double pc = static_cast<double>(c[i]) - (i > 0 ? static_cast<double>(c[i - 1]) : 0.0);
  return (marginal_[j + 1] - marginal_[j]) * pc;
}

double EnvSampler::point_density(int i, int j, double x, double y) const {
  if (layout_.kind() == LayoutKind::kLatLong) {
    // The pixel's band, from the same row edges sample_in_pixel() draws in (no trigonometry).
    const double om = 2 * kPi / w_ * (band_z_[j] - band_z_[j + 1]);
    return om > 0 ? 1.0 / om : 0.0;
  }
  const double jac = layout_jacobian(layout_, i, j, x, y);
  if (!(jac > 0)) return 0.0;
  double area = 1.0;
  if (is_disc(layout_.kind())) {
    Vec3 d;
    constexpr double e = 1e-9;
    const bool inside = layout_.direction(i + e, j + e, &d) && layout_.direction(i + 1 - e, j + e, &d) &&
                        layout_.direction(i + e, j + 1 - e, &d) && layout_.direction(i + 1 - e, j + 1 - e, &d);
    if (!inside) {
      // Rim pixel: its in-domain area from its exact solid angle and the Jacobian at its
      // representative point (the documented approximation).
      Vec3 rep;
      if (!layout_.pixel_direction(i, j, &rep)) return 0.0;
      double rx, ry;
      layout_.image_point(rep, &rx, &ry);
      rx = std::clamp(rx, i + e, i + 1 - e);
      ry = std::clamp(ry, j + e, j + 1 - e);
      const double jr = layout_jacobian(layout_, i, j, rx, ry);
      if (!(jr > 0)) return 0.0;
      area = std::min(1.0, layout_.solid_angle(i, j) / jr);
    }
  }
  return 1.0 / (area * jac);
}

bool EnvSampler::sample(double u1, double u2, double u3, double u4, EnvSample* s) const {
  if (total_ <= 0) return false;
  // Row: first j with u1 < marginal[j + 1].
  auto mit = std::upper_bound(marginal_.begin() + 1, marginal_.end(), u1);
  int j = static_cast<int>(mit - marginal_.begin()) - 1;
  j = std::clamp(j, 0, h_ - 1);
  while (j > 0 && marginal_[j + 1] - marginal_[j] <= 0) --j;  // u1 rounding onto an empty row
  const float* c = cond_.data() + static_cast<std::size_t>(j) * w_;
  const float* cit = std::upper_bound(c, c + w_, static_cast<float>(u2),
                                      [](float a, float b) { return a < b; });
  const int i = std::clamp(static_cast<int>(cit - c), 0, w_ - 1);
  return sample_in_pixel(i, j, rest_probability(i, j), u3, u4, s);
}

bool EnvSampler::sample_bright(double u1, double, double u3, double u4, EnvSample* s) const {
  if (bright_.empty()) return false;
  const std::size_t k = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(bright_cdf_.begin(), bright_cdf_.end(), u1) - bright_cdf_.begin()),
      bright_.size() - 1);
  const int i = static_cast<int>(bright_[k] % static_cast<std::uint64_t>(w_));
  const int j = static_cast<int>(bright_[k] / static_cast<std::uint64_t>(w_));
  return sample_in_pixel(i, j, bright_cdf_[k] - (k > 0 ? bright_cdf_[k - 1] : 0.0), u3, u4, s);
}

bool EnvSampler::sample_in_pixel(int i, int j, double p, double u3, double u4, EnvSample* s) const {
  if (!(p > 0)) return false;
  s->x = i;
  s->y = j;
  if (layout_.kind() == LayoutKind::kLatLong) {
    const double phi = 2 * kPi * ((i + u3) / w_ - 0.5);
    const double z_top = band_z_[j], z_bot = band_z_[j + 1];  // sin e
    const double z = z_bot + (z_top - z_bot) * u4;
    const double rxy = std::sqrt(std::max(0.0, 1 - z * z));
    s->direction = Vec3(std::sin(phi) * rxy, z, -std::cos(phi) * rxy);
    s->pdf = p * point_density(i, j, 0, 0);
    return s->pdf > 0;
  }
  // Rejection inside a rim pixel: further points from a generator seeded by (u3, u4), so that
  // the accepted point is uniform over pixel ∩ domain.
  std::uint64_t state = static_cast<std::uint64_t>(u3 * 0x1.0p32) * 0x9E3779B97F4A7C15ull ^
                        static_cast<std::uint64_t>(u4 * 0x1.0p32);
  for (int attempt = 0; attempt < 64; ++attempt) {
    const double x = i + u3, y = j + u4;
    Vec3 d;
    if (layout_.direction(x, y, &d)) {
      s->direction = d;
      s->pdf = p * point_density(i, j, x, y);
      return s->pdf > 0;
    }
    retry_point(&state, &u3, &u4);
  }
  return false;
}

double EnvSampler::pdf(const Vec3& d) const {
  if (!usable()) return 0.0;
  double x, y;
  layout_.image_point(d, &x, &y);
  return pdf_at(x, y);
}

double EnvSampler::pdf_at(double x, double y) const {
  if (!usable()) return 0.0;
  const int i = std::clamp(static_cast<int>(std::floor(x)), 0, w_ - 1);
  const int j = std::clamp(static_cast<int>(std::floor(y)), 0, h_ - 1);
  const double p = pixel_probability(i, j);
  if (!(p > 0)) return 0.0;
  constexpr double e = 1e-9;
  return p * point_density(i, j, std::clamp(x, i + e, i + 1 - e), std::clamp(y, j + e, j + 1 - e));
}

std::size_t EnvSampler::memory_bytes() const {
  return cond_.size() * sizeof(float) + (marginal_.size() + band_z_.size()) * sizeof(double) +
         bright_.size() * (sizeof(std::uint64_t) + sizeof(double));
}

}  // namespace probe
