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

void RangeAnalysis::Part::note_channel_max(float m, bool is_neutral) {
  if (m > d.max_channel) {
    d.max_channel = m;
    near_floor = static_cast<float>(m - half_step(m));
    near_max.erase(near_max.begin(), near_max.lower_bound(near_floor));
  }
  // The map keeps every value near the running maximum (so pruning stays exact as it rises),
  // counting only the neutral pixels.
  if (m >= near_floor) near_max[m] += is_neutral ? 1 : 0;
}

void RangeAnalysis::Part::merge(const Part& o) {
  sky.merge(o.sky);
  ground.merge(o.ground);
  up += o.up;
  down += o.down;
  d.at_half_ceiling += o.d.at_half_ceiling;
  d.zero_pixels += o.d.zero_pixels;
  // Why this is exact: each part kept every value at or above its own floor, which is at most
  // the merged one (the floor rises with the maximum), and counts add.
  for (const auto& [v, c] : o.near_max) near_max[v] += c;
  if (o.d.max_channel > d.max_channel) {
    d.max_channel = o.d.max_channel;
    near_floor = o.near_floor;
  }
  near_max.erase(near_max.begin(), near_max.lower_bound(near_floor));
  // Strictly greater, as in the pass: the first brightest pixel in row order wins.
  if (o.d.peak_luminance > d.peak_luminance) {
    d.peak_luminance = o.d.peak_luminance;
    d.peak_x = o.d.peak_x;
    d.peak_y = o.d.peak_y;
    d.peak_in_sky = o.d.peak_in_sky;
    peak_neutral = o.peak_neutral;
  }
}

void RangeAnalysis::add_group(int j0, int j1, int y0, const float* r, const float* g, const float* b,
                              Part* part) const {
  const int w = layout_.width();
  std::vector<double> omega(w), up(w), down(w);
  Part& p = *part;
  for (int j = j0; j < j1; ++j) {
    layout_.row_weights(j, omega.data(), up.data(), down.data());
    const std::size_t o = static_cast<std::size_t>(j - y0) * w;
    for (int i = 0; i < w; ++i) {
      if (omega[i] <= 0.0) continue;
      const float cr = r[o + i], cg = g[o + i], cb = b[o + i];
      const double l = w_[0] * cr + w_[1] * cg + w_[2] * cb;
      const bool sky = up[i] > down[i];  // same rule as PhotometryPass
      // Each pixel goes to one region; the whole map is their merge (finish), half the work.
      if (statistics_) (sky ? p.sky : p.ground).add(p.sky.hist.bin(l), l, omega[i]);
      p.up += l * up[i];
      p.down += l * down[i];
      const float m = std::max(cr, std::max(cg, cb));
      if (half_source_ && m >= 65504.0f)
        p.d.at_half_ceiling += (cr >= 65504.0f) + (cg >= 65504.0f) + (cb >= 65504.0f);
      if (m == 0.0f) ++p.d.zero_pixels;
      if (m > 0.0f && m >= p.near_floor) p.note_channel_max(m, neutral(cr, cg, cb, m));
      if (l > p.d.peak_luminance) {
        p.d.peak_luminance = l;
        p.d.peak_x = i;
        p.d.peak_y = j;
        p.d.peak_in_sky = sky;
        p.peak_neutral = cr == cg && cg == cb;
      }
    }
  }
}

void RangeAnalysis::add_rows(int y0, int n, const float* r, const float* g, const float* b) {
  // Groups of kGroupRows aligned to absolute rows: the same groups whatever the strips and threads.
  const int first = y0 / kGroupRows, last = (y0 + n - 1) / kGroupRows;
  const int groups = n > 0 ? last - first + 1 : 0;
  if (parts_.size() < static_cast<std::size_t>(groups)) parts_.resize(groups);
  parallel_for(groups, 1, threads_, [&](int g0, int g1) {
    for (int k = g0; k < g1; ++k) {
      const int j0 = std::max(y0, (first + k) * kGroupRows);
      const int j1 = std::min(y0 + n, (first + k + 1) * kGroupRows);
      add_group(j0, j1, y0, r, g, b, &parts_[k]);
    }
  });
  for (int k = 0; k < groups; ++k) {
    Part& p = parts_[k];
    all_.merge(p);
    p.sky.hist.clear();
    p.ground.hist.clear();
    p.sky = Region{std::move(p.sky.hist)};
    p.ground = Region{std::move(p.ground.hist)};
    p.up = p.down = 0.0;
    p.d = DefectReport{};
    p.near_max.clear();
    p.near_floor = 0.0f;
    p.peak_neutral = false;
  }
}

RangeResult RangeAnalysis::finish(double k) const {
  RangeResult res;
  const DefectReport& d_ = all_.d;
  Region whole = all_.sky;
  whole.merge(all_.ground);
  res.whole = whole.stats(k);
  res.sky = all_.sky.stats(k);
  res.horizontal_illuminance_lux = all_.up * k;
  res.downward_illuminance_lux = all_.down * k;
  res.defects = d_;
  const double floor = d_.max_channel - half_step(d_.max_channel);
  std::uint64_t near = 0;
  for (const auto& [v, c] : all_.near_max)
    if (v >= floor) near += c;
  res.defects.near_max_pixels = near;
  res.defects.plateau = near >= static_cast<std::uint64_t>(plateau_pixels_);
  // Why: a sensor that saturates gives the same code in every channel after white balance, so a
  // neutral brightest pixel that also holds the largest channel value is the mark of clipping.
  const float peak_max = static_cast<float>(d_.max_channel);
  res.defects.neutral_peak = all_.peak_neutral && d_.peak_luminance > 0.0 &&
                             std::fabs(d_.peak_luminance / (w_[0] + w_[1] + w_[2]) - peak_max) <=
                                 half_step(peak_max);
  return res;
}

}  // namespace probe
