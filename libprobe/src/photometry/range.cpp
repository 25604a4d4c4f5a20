#include "probe/photometry/range.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace probe {

double half_step(double v) {
  if (!(v > 0.0)) return 0.0;
  int e = 0;
  std::frexp(v, &e);  // v = f · 2^e, f in [0.5, 1): floor(log2 v) = e − 1
  return std::ldexp(1.0, e - 1 - 10);
}

void RangeAnalysis::Region::add(long bin, double l, double omega) {
  hist.add(bin, l, omega);
  min = std::min(min, l);
  max = std::max(max, l);
  if (l > 0.0) min_positive = std::min(min_positive, l);
  sum_l += l * omega;
  sum_omega += omega;
}

void RangeAnalysis::Region::merge(const Region& o) {
  hist.merge(o.hist);
  min = std::min(min, o.min);
  max = std::max(max, o.max);
  min_positive = std::min(min_positive, o.min_positive);
  sum_l += o.sum_l;
  sum_omega += o.sum_omega;
}

LuminanceStats RangeAnalysis::Region::stats(double k) const {
  LuminanceStats s;
  if (sum_omega <= 0.0) return s;
  s.min = min * k;
  s.max = max * k;
  s.mean = sum_l / sum_omega * k;
  s.min_positive = min_positive < 1e300 ? min_positive * k : 0.0;
  // The paper's dynamic range: luminance below 1 cd/m² counts as 1.
  s.dynamic_range_floor1 = std::max(s.max, 1.0) / std::max(s.min, 1.0);
  s.dynamic_range = s.min_positive > 0.0 ? s.max / s.min_positive : 0.0;
  for (std::size_t i = 0; i < kPercentiles.size(); ++i)
    s.percentiles[i] = hist.percentile(kPercentiles[i], sum_omega) * k;
  s.solid_angle_sr = sum_omega;
  return s;
}

RangeAnalysis::RangeAnalysis(const Layout& layout, const std::array<double, 3>& weights,
                             int plateau_pixels, bool half_source, bool statistics)
    : layout_(layout), w_(weights), plateau_pixels_(plateau_pixels), half_source_(half_source),
      statistics_(statistics) {}

namespace {

// All three channels within one half-float step of the largest.
bool neutral(float r, float g, float b, float m) {
  const double tol = half_step(m);
  return m - r <= tol && m - g <= tol && m - b <= tol;
}

}  // namespace

void RangeAnalysis::note_channel_max(float m, bool is_neutral) {
  if (m > d_.max_channel) {
    d_.max_channel = m;
    near_floor_ = static_cast<float>(m - half_step(m));
    near_max_.erase(near_max_.begin(), near_max_.lower_bound(near_floor_));
  }
  // The map keeps every value near the running maximum (so pruning stays exact as it rises),
  // counting only the neutral pixels.
  if (m >= near_floor_) near_max_[m] += is_neutral ? 1 : 0;
}

void RangeAnalysis::add_rows(int y0, int n, const float* r, const float* g, const float* b) {
  const int parts = statistics_ ? kParts : 1;
  const int first = statistics_ ? 0 : 1;
  if (threads_ == 1 || parts == 1) {
    for (int t = first; t < kParts; ++t) add_rows_part(t, y0, n, r, g, b);
    return;
  }
  parallel_for(parts, 1, threads_, [&](int t0, int t1) {
    for (int t = t0; t < t1; ++t) add_rows_part(first + t, y0, n, r, g, b);
  });
}

void RangeAnalysis::add_rows_part(int part, int y0, int n, const float* r, const float* g, const float* b) {
  if (part == 0 && !statistics_) return;
  const int w = layout_.width();
  std::vector<double> omega, up, down;  // the weights of rows that differ along the row
  for (int k = 0; k < n; ++k) {
    const int j = y0 + k;
    const std::size_t o = static_cast<std::size_t>(k) * w;
    double wo = 0.0, wu = 0.0, wd = 0.0;
    if (layout_.uniform_row_weights(j, &wo, &wu, &wd)) {
      const auto same = [](double v) { return [v](int) { return v; }; };
      add_row(part, j, r + o, g + o, b + o, same(wo), same(wu), same(wd));
    } else {
      if (omega.empty()) omega.resize(w), up.resize(w), down.resize(w);
      layout_.row_weights(j, omega.data(), up.data(), down.data());
      const auto at = [](const std::vector<double>& v) { return [&v](int i) { return v[i]; }; };
      add_row(part, j, r + o, g + o, b + o, at(omega), at(up), at(down));
    }
  }
}

// One row of one part. Why a template on the weights: a lat-long row's pixels share one set,
// read as scalars instead of filled into three rows (a tenth of the pass at 16k); the sums
// take the same values in the same order either way, so the bits do not change.
template <typename Weight>
void RangeAnalysis::add_row(int part, int j, const float* r, const float* g, const float* b, Weight omega,
                            Weight up, Weight down) {
  const int w = layout_.width();
  if (part == 0) {
    for (int i = 0; i < w; ++i) {
      if (omega(i) <= 0.0) continue;
      const double l = w_[0] * r[i] + w_[1] * g[i] + w_[2] * b[i];
      const bool sky = up(i) > down(i);  // same rule as PhotometryPass
      // Each pixel goes to one region; the whole map is their merge (finish), half the work.
      (sky ? sky_ : ground_).add(sky_.hist.bin(l), l, omega(i));
    }
    return;
  }
  for (int i = 0; i < w; ++i) {
    if (omega(i) <= 0.0) continue;
    const float cr = r[i], cg = g[i], cb = b[i];
    const double l = w_[0] * cr + w_[1] * cg + w_[2] * cb;
    const bool sky = up(i) > down(i);
    up_ += l * up(i);
    down_ += l * down(i);
    const float m = std::max(cr, std::max(cg, cb));
    if (half_source_ && m >= 65504.0f)
      d_.at_half_ceiling += (cr >= 65504.0f) + (cg >= 65504.0f) + (cb >= 65504.0f);
    if (m == 0.0f) ++d_.zero_pixels;
    if (m > 0.0f && m >= near_floor_) note_channel_max(m, neutral(cr, cg, cb, m));
    if (l > d_.peak_luminance) {
      d_.peak_luminance = l;
      d_.peak_x = i;
      d_.peak_y = j;
      d_.peak_in_sky = sky;
      peak_neutral_ = cr == cg && cg == cb;
    }
  }
}

RangeResult RangeAnalysis::finish(double k) const {
  RangeResult res;
  Region whole = sky_;
  whole.merge(ground_);
  res.whole = whole.stats(k);
  res.sky = sky_.stats(k);
  res.horizontal_illuminance_lux = up_ * k;
  res.downward_illuminance_lux = down_ * k;
  res.defects = d_;
  const double floor = d_.max_channel - half_step(d_.max_channel);
  std::uint64_t near = 0;
  for (const auto& [v, c] : near_max_)
    if (v >= floor) near += c;
  res.defects.near_max_pixels = near;
  res.defects.plateau = near >= static_cast<std::uint64_t>(plateau_pixels_);
  // Why: a sensor that saturates gives the same code in every channel after white balance, so a
  // neutral brightest pixel that also holds the largest channel value is the mark of clipping.
  const float peak_max = static_cast<float>(d_.max_channel);
  res.defects.neutral_peak = peak_neutral_ && d_.peak_luminance > 0.0 &&
                             std::fabs(d_.peak_luminance / (w_[0] + w_[1] + w_[2]) - peak_max) <=
                                 half_step(peak_max);
  return res;
}

}  // namespace probe
