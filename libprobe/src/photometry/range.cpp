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

template <typename Luminance>
void RangeAnalysis::Region::add_row(int n, double omega, Luminance l_at) {
  // add() for each pixel in turn, with the sums in registers. (Keeping the current bin in
  // registers too was slower: with camera noise neighbouring pixels change bin at random.)
  double mn = min, mx = max, mp = min_positive, sl = sum_l, so = sum_omega;
  for (int i = 0; i < n; ++i) {
    const double l = l_at(i);
    hist.add(hist.bin(l), l, omega);
    mn = std::min(mn, l);
    mx = std::max(mx, l);
    if (l > 0.0) mp = std::min(mp, l);
    sl += l * omega;
    so += omega;
  }
  min = mn;
  max = mx;
  min_positive = mp;
  sum_l = sl;
  sum_omega = so;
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

void RangeAnalysis::add_rows(int y0, int n, const float* r, const float* g, const float* b,
                             const std::function<void()>& alongside) {
  const int first = statistics_ ? 0 : 1;
  // Tasks first … kParts − 1 are the parts, task kParts the one alongside.
  const int tasks = kParts - first + (alongside ? 1 : 0);
  const auto run = [&](int t) {
    if (first + t < kParts) add_rows_part(first + t, y0, n, r, g, b);
    else alongside();
  };
  if (threads_ == 1 || tasks == 1) {
    for (int t = 0; t < tasks; ++t) run(t);
    return;
  }
  parallel_for(tasks, 1, threads_, [&](int t0, int t1) {
    for (int t = t0; t < t1; ++t) run(t);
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
      add_row<true>(part, j, r + o, g + o, b + o, &wo, &wu, &wd);
    } else {
      if (omega.empty()) omega.resize(w), up.resize(w), down.resize(w);
      layout_.row_weights(j, omega.data(), up.data(), down.data());
      add_row<false>(part, j, r + o, g + o, b + o, omega.data(), up.data(), down.data());
    }
  }
}

// One row of one part; pixel i's weights are omega[i], up[i], down[i], or with Uniform (a
// lat-long row) omega[0], up[0], down[0] for every pixel. Why the uniform path: read as
// scalars instead of filled into three rows (a tenth of the pass at 16k), and a row in one
// region whose running sums stay in registers. Every sum takes the same values in the same
// order on either path, so the bits do not change.
template <bool Uniform>
void RangeAnalysis::add_row(int part, int j, const float* r, const float* g, const float* b, const double* omega,
                            const double* up, const double* down) {
  const int w = layout_.width();
  const auto at = [](const double* v, int i) { return v[Uniform ? 0 : i]; };
  if (part == 0) {
    if constexpr (Uniform) {
      if (!(omega[0] > 0.0)) return;
      Region& reg = up[0] > down[0] ? sky_ : ground_;  // same rule as PhotometryPass
      // By value: the pointers and weights then stay in registers across the bins' stores.
      reg.add_row(w, omega[0], [r, g, b, wt = w_](int i) { return wt[0] * r[i] + wt[1] * g[i] + wt[2] * b[i]; });
    } else {
      for (int i = 0; i < w; ++i) {
        if (at(omega, i) <= 0.0) continue;
        const double l = w_[0] * r[i] + w_[1] * g[i] + w_[2] * b[i];
        const bool sky = at(up, i) > at(down, i);
        // Each pixel goes to one region; the whole map is their merge (finish), half the work.
        (sky ? sky_ : ground_).add(sky_.hist.bin(l), l, at(omega, i));
      }
    }
    return;
  }
  double up_sum = up_, down_sum = down_;
  std::uint64_t zeros = d_.zero_pixels;
  for (int i = 0; i < w; ++i) {
    if (at(omega, i) <= 0.0) continue;
    const float cr = r[i], cg = g[i], cb = b[i];
    const double l = w_[0] * cr + w_[1] * cg + w_[2] * cb;
    up_sum += l * at(up, i);
    down_sum += l * at(down, i);
    const float m = std::max(cr, std::max(cg, cb));
    if (half_source_ && m >= 65504.0f)
      d_.at_half_ceiling += (cr >= 65504.0f) + (cg >= 65504.0f) + (cb >= 65504.0f);
    zeros += m == 0.0f;
    if (m > 0.0f && m >= near_floor_) note_channel_max(m, neutral(cr, cg, cb, m));
    if (l > d_.peak_luminance) {
      d_.peak_luminance = l;
      d_.peak_x = i;
      d_.peak_y = j;
      d_.peak_in_sky = at(up, i) > at(down, i);
      peak_neutral_ = cr == cg && cg == cb;
    }
  }
  up_ = up_sum;
  down_ = down_sum;
  d_.zero_pixels = zeros;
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
