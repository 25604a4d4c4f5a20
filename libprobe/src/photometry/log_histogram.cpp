#include "probe/photometry/log_histogram.h"

#include <algorithm>
#include <cmath>

namespace probe {

LogHistogram::LogHistogram() {
  const std::size_t n = static_cast<std::size_t>(kMaxExp - kMinExp) * kBinsPerOctave;
  weight_.assign(n, 0.0);
  lo_.assign(n, 1e300);
  hi_.assign(n, 0.0);
}

long LogHistogram::bin(double l) const {
  if (!(l > 0.0)) return -1;
  // Why frexp and not log2: 1/64 of the mantissa range per bin is as good for percentiles (each
  // bin keeps its extremes) and costs a few bit operations instead of a log per pixel.
  int e = 0;
  const double f = std::frexp(l, &e);  // l = f · 2^e, f in [0.5, 1)
  const long b = static_cast<long>(e - 1 - kMinExp) * kBinsPerOctave +
                 static_cast<long>((2.0 * f - 1.0) * kBinsPerOctave);
  return std::clamp(b, 0L, static_cast<long>(weight_.size()) - 1);
}

void LogHistogram::add(long b, double l, double omega) {
  if (b < 0) {
    zero_weight_ += omega;
    return;
  }
  weight_[b] += omega;
  lo_[b] = std::min(lo_[b], l);
  hi_[b] = std::max(hi_[b], l);
}

// Why: exact sorting would need every pixel in memory (1 GB at 16k); a histogram of 64 bins per
// octave holds the answer to within 1.6 % in the worst case and exactly whenever the percentile falls in
// a bin holding one value (uniform and two-level maps, plateaus), which the tests rely on.
double LogHistogram::percentile(double p, double total) const {
  if (total <= 0.0) return 0.0;
  const double target = p / 100.0 * total;
  double cum = zero_weight_;
  if (cum >= target && zero_weight_ > 0.0) return 0.0;
  for (std::size_t b = 0; b < weight_.size(); ++b) {
    if (weight_[b] <= 0.0) continue;
    if (cum + weight_[b] >= target) {
      if (lo_[b] == hi_[b]) return lo_[b];
      const double f = std::clamp((target - cum) / weight_[b], 0.0, 1.0);
      return lo_[b] * std::pow(hi_[b] / lo_[b], f);
    }
    cum += weight_[b];
  }
  for (std::size_t b = weight_.size(); b-- > 0;)
    if (weight_[b] > 0.0) return hi_[b];
  return 0.0;
}

void LogHistogram::merge(const LogHistogram& o) {
  for (std::size_t b = 0; b < weight_.size(); ++b) {
    weight_[b] += o.weight_[b];
    lo_[b] = std::min(lo_[b], o.lo_[b]);
    hi_[b] = std::max(hi_[b], o.hi_[b]);
  }
  zero_weight_ += o.zero_weight_;
}

double LogHistogram::total_weight() const {
  double t = zero_weight_;
  for (double w : weight_) t += w;
  return t;
}

}  // namespace probe
