// Environment importance sampling (env_sampling.h).
#include "probe/render/env_sampling.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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

namespace {

// Vose's construction of an alias table over n ≥ 1 outcomes of weights wgt (≥ 0, sum > 0): one
// sweep with two cursors instead of the small/large work lists, so that the only scratch is the
// residuals (q, n doubles). On return q[k] is the threshold of outcome k and alias[k] its
// alias; a uniform index k and fraction f pick k if f < q[k], else alias[k]. Zero weights get
// q = 0 (never picked).
void build_alias(const double* wgt, std::size_t n, double sum, double* q, std::uint32_t* alias) {
  for (std::size_t k = 0; k < n; ++k) {
    q[k] = wgt[k] * (static_cast<double>(n) / sum);
    alias[k] = static_cast<std::uint32_t>(k);
  }
  auto next_small = [&](std::size_t k) { while (k < n && !(q[k] < 1)) ++k; return k; };
  auto next_large = [&](std::size_t k) { while (k < n && q[k] < 1) ++k; return k; };
  std::size_t scan = next_small(0);  // every small outcome before it has been given an alias
  std::size_t large = next_large(0);
  std::size_t s = scan;
  while (s < n && large < n) {
    alias[s] = static_cast<std::uint32_t>(large);  // s keeps q[s], gives 1 − q[s] to large
    q[large] -= 1 - q[s];
    if (s == scan) scan = next_small(scan + 1);
    if (q[large] < 1) {  // large became small
      if (q[large] < 0) q[large] = 0;  // rounding
      const std::size_t was = large;
      large = next_large(large + 1);
      if (was < scan) {  // the scan has passed it: it is the next small to serve
        s = was;
        continue;
      }
    }
    s = scan;
  }
  // Left over (rounding): residuals within rounding of 1; and outcomes never served.
  for (std::size_t k = 0; k < n; ++k)
    if (alias[k] == k) q[k] = 1;
}

}  // namespace

EnvSampler::EnvSampler(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                       double split_threshold, int threads)
    : layout_(layout), w_(layout.width()), h_(layout.height()), split_(split_threshold) {
  if (img.width() != w_ || img.height() != h_)
    throw DataError("", "environment image is " + std::to_string(img.width()) + "x" + std::to_string(img.height()) +
                            " but its layout is " + std::to_string(w_) + "x" + std::to_string(h_));
  r_ = img.plane(0);
  g_ = img.plane(1);
  b_ = img.plane(2);
  wr_ = weights[0];
  wg_ = weights[1];
  wb_ = weights[2];
  rows_.resize(static_cast<std::size_t>(w_) * h_);
  marginal_.resize(static_cast<std::size_t>(h_));
  std::vector<double> q(h_), row_sum(h_);
  std::vector<std::uint32_t> alias(h_);
  // The rows' tables on every core (a 16k map has 134 M pixels): each strip of rows keeps its
  // bright pixels apart; they are joined in row order and every sum is taken in pixel order
  // below, so the tables do not depend on the thread count.
  constexpr int kStrip = 64;
  const int strips = (h_ + kStrip - 1) / kStrip;
  std::vector<std::vector<std::uint64_t>> strip_bright(strips);
  std::vector<std::vector<double>> strip_bright_w(strips);
  parallel_for(strips, 1, threads, [&](int s0, int s1) {
    std::vector<double> omega(w_), row(w_), rq(w_);
    std::vector<std::uint32_t> ra(w_);
    for (int s = s0; s < s1; ++s) {
      for (int j = s * kStrip; j < std::min(h_, (s + 1) * kStrip); ++j) {
        layout.row_weights(j, omega.data(), nullptr, nullptr);
        double sum = 0;
        const std::size_t o = static_cast<std::size_t>(j) * w_;
        for (int i = 0; i < w_; ++i) {
          const double y = luminance(o + i);
          double wgt = y * omega[i];
          if (wgt > 0 && y > split_threshold) {  // the bright part's
            strip_bright[s].push_back(o + i);
            strip_bright_w[s].push_back(wgt);
            wgt = 0;
          }
          sum += wgt;
          row[i] = wgt;
        }
        Alias* a = rows_.data() + o;
        if (sum > 0) {
          build_alias(row.data(), w_, sum, rq.data(), ra.data());
          for (int i = 0; i < w_; ++i) a[i] = Alias{static_cast<float>(rq[i]), ra[i]};
        } else {
          for (int i = 0; i < w_; ++i) a[i] = Alias{1.0f, static_cast<std::uint32_t>(i)};  // never picked
        }
        row_sum[j] = sum;
      }
    }
  });
  for (int j = 0; j < h_; ++j) total_ += row_sum[j];
  std::vector<double> bright_w;
  for (int s = 0; s < strips; ++s) {
    bright_.insert(bright_.end(), strip_bright[s].begin(), strip_bright[s].end());
    bright_w.insert(bright_w.end(), strip_bright_w[s].begin(), strip_bright_w[s].end());
  }
  for (double wgt : bright_w) bright_total_ += wgt;
  if (total_ > 0) {
    build_alias(row_sum.data(), h_, total_, q.data(), alias.data());
    for (int j = 0; j < h_; ++j) marginal_[j] = RowAlias{q[j], alias[j]};
    inv_total_ = 1 / total_;
  }
  if (bright_total_ > 0) {
    std::vector<double> bq(bright_.size());
    std::vector<std::uint32_t> ba(bright_.size());
    build_alias(bright_w.data(), bright_.size(), bright_total_, bq.data(), ba.data());
    bright_alias_.resize(bright_.size());
    for (std::size_t k = 0; k < bright_.size(); ++k) bright_alias_[k] = Alias{static_cast<float>(bq[k]), ba[k]};
    inv_bright_total_ = 1 / bright_total_;
  }
  if (layout.kind() == LayoutKind::kLatLong) {
    band_z_.resize(static_cast<std::size_t>(h_) + 1);
    for (int j = 0; j <= h_; ++j) band_z_[j] = std::cos(kPi * j / h_);
    col_cs_.resize(2 * static_cast<std::size_t>(w_));
    for (int i = 0; i < w_; ++i) {
      const double phi = 2 * kPi * (static_cast<double>(i) / w_ - 0.5);
      col_cs_[2 * i] = std::cos(phi);
      col_cs_[2 * i + 1] = std::sin(phi);
    }
  }
}

double bright_threshold(const Image& img, const Layout& layout, const std::array<double, 3>& weights) {
  // Ω and Y·Ω per 1/16-stop bin of log2 Y, from 2^-64 to 2^64 (brighter or dimmer pixels go
  // to the end bins).
  constexpr int kPerStop = 16, kLo = -64, kBins = 128 * kPerStop;
  std::vector<double> omega_of(kBins, 0.0), power_of(kBins, 0.0);
  double edges[kPerStop];
  for (int k = 0; k < kPerStop; ++k) edges[k] = std::exp2(static_cast<double>(k) / kPerStop);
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
      // floor((log2 y − kLo) · kPerStop) without the logarithm: y = m 2^e, 2m in [1, 2), and
      // the 1/16 stop within the octave from 2m against the edges 2^(k/16) (4 comparisons).
      std::uint64_t bits;
      std::memcpy(&bits, &y, sizeof bits);
      const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1022;  // y = m 2^e, m in [½, 1)
      bits = (bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull;
      double m2;  // 2m in [1, 2)
      std::memcpy(&m2, &bits, sizeof m2);
      int k = 0;
      for (int step = kPerStop / 2; step > 0; step /= 2)
        if (m2 >= edges[k + step]) k += step;
      // (A subnormal y, e = −1022, lands in bin 0 as it did through log2.)
      const int bin = std::clamp((e - 1 - kLo) * kPerStop + k, 0, kBins - 1);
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
  const double y = luminance(static_cast<std::size_t>(j) * w_ + i);
  const double wgt = y * layout_.solid_angle(i, j);
  if (!(wgt > 0)) return 0.0;
  return wgt * (y > split_ ? inv_bright_total_ : inv_total_);
}

double EnvSampler::point_density(int i, int j, double x, double y) const {
  if (layout_.kind() == LayoutKind::kLatLong) {
    // The pixel's band, whose height in z sample_in_pixel() draws from.
    const double om = layout_.solid_angle(i, j);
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
  // Row, then pixel: an index from the uniform's integer part, the alias decision from its
  // fraction.
  const double vj = u1 * h_;
  int j = std::min(static_cast<int>(vj), h_ - 1);
  const RowAlias& m = marginal_[j];
  if (!(vj - j < m.q)) j = static_cast<int>(m.alias);
  const double vi = u2 * w_;
  int i = std::min(static_cast<int>(vi), w_ - 1);
  const Alias& a = rows_[static_cast<std::size_t>(j) * w_ + i];
  if (!(vi - i < a.q)) i = static_cast<int>(a.alias);
  return sample_in_pixel(i, j, u3, u4, s);
}

bool EnvSampler::sample_bright(double u1, double, double u3, double u4, EnvSample* s) const {
  if (bright_.empty()) return false;
  const double v = u1 * static_cast<double>(bright_.size());
  std::size_t k = std::min(static_cast<std::size_t>(v), bright_.size() - 1);
  if (!(v - static_cast<double>(k) < bright_alias_[k].q)) k = bright_alias_[k].alias;
  const int i = static_cast<int>(bright_[k] % static_cast<std::uint64_t>(w_));
  const int j = static_cast<int>(bright_[k] / static_cast<std::uint64_t>(w_));
  return sample_in_pixel(i, j, u3, u4, s);
}

bool EnvSampler::sample_in_pixel(int i, int j, double u3, double u4, EnvSample* s) const {
  s->x = i;
  s->y = j;
  if (layout_.kind() == LayoutKind::kLatLong) {
    // φ = φ0 + d, d uniform in [0, 2π/w): the edge's cos and sin turned by d.
    const double d = (2 * kPi / w_) * u3;
    double sd, cd;
    if (w_ >= 256) {  // d < 0.0246: the series' first omitted terms, d^9/9! and d^10/10!, < 1e-20
      const double d2 = d * d;
      sd = d + d * d2 * (-0.16666666666666666 + d2 * (0.008333333333333333 + d2 * (-0.0001984126984126984)));
      cd = 1 + d2 * (-0.5 + d2 * (0.041666666666666664 + d2 * (-0.001388888888888889 + d2 * (2.48015873015873e-05))));
    } else {
      sd = std::sin(d);
      cd = std::cos(d);
    }
    const double c0 = col_cs_[2 * static_cast<std::size_t>(i)], s0 = col_cs_[2 * static_cast<std::size_t>(i) + 1];
    // z uniform over the band's height Ω / (2π / w), down from its top edge.
    const double z = band_z_[j] - layout_.solid_angle(i, j) * (w_ / (2 * kPi)) * u4;
    const double rxy = std::sqrt(std::max(0.0, 1 - z * z));
    s->direction = Vec3((s0 * cd + c0 * sd) * rxy, z, -(c0 * cd - s0 * sd) * rxy);
    s->pdf = latlong_pdf(i, j);
    return s->pdf > 0;
  }
  const double p = pixel_probability(i, j);
  if (!(p > 0)) return false;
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
  if (layout_.kind() == LayoutKind::kLatLong) return latlong_pdf(i, j);
  const double p = pixel_probability(i, j);
  if (!(p > 0)) return 0.0;
  constexpr double e = 1e-9;
  return p * point_density(i, j, std::clamp(x, i + e, i + 1 - e), std::clamp(y, j + e, j + 1 - e));
}

double EnvSampler::realised_probability(int i, int j) const {
  if (i < 0 || j < 0 || i >= w_ || j >= h_) return 0.0;
  const std::uint64_t k = static_cast<std::uint64_t>(j) * w_ + i;
  const auto it = std::lower_bound(bright_.begin(), bright_.end(), k);
  if (it != bright_.end() && *it == k) {
    const std::size_t n = static_cast<std::size_t>(it - bright_.begin());
    double p = bright_alias_[n].q;
    for (const Alias& a : bright_alias_)
      if (a.alias == n && &a != &bright_alias_[n]) p += 1 - static_cast<double>(a.q);
    return p / static_cast<double>(bright_.size());
  }
  if (total_ <= 0) return 0.0;
  double pj = std::min(1.0, marginal_[j].q);
  for (int r = 0; r < h_; ++r)
    if (r != j && marginal_[r].alias == static_cast<std::uint32_t>(j)) pj += 1 - marginal_[r].q;
  const Alias* row = rows_.data() + static_cast<std::size_t>(j) * w_;
  double pi = row[i].q;
  for (int c = 0; c < w_; ++c)
    if (c != i && row[c].alias == static_cast<std::uint32_t>(i)) pi += 1 - static_cast<double>(row[c].q);
  return pj / h_ * pi / w_;
}

std::size_t EnvSampler::table_bytes(int w, int h, std::size_t n_bright) {
  return static_cast<std::size_t>(w) * h * sizeof(Alias) + static_cast<std::size_t>(h) * sizeof(RowAlias) +
         (static_cast<std::size_t>(h) + 1 + 2 * static_cast<std::size_t>(w)) * sizeof(double) +
         n_bright * (sizeof(std::uint64_t) + sizeof(Alias));
}

std::size_t EnvSampler::memory_bytes() const {
  return rows_.size() * sizeof(Alias) + marginal_.size() * sizeof(RowAlias) +
         (band_z_.size() + col_cs_.size()) * sizeof(double) +
         bright_.size() * sizeof(std::uint64_t) + bright_alias_.size() * sizeof(Alias);
}

}  // namespace probe
