#include "probe/photometry/log_histogram.h"

#include <algorithm>
#include <cmath>

namespace probe {

LogHistogram::LogHistogram() : bins_(static_cast<std::size_t>(kMaxExp - kMinExp) * kBinsPerOctave) {}

// Why: exact sorting would need every pixel in memory (1 GB at 16k); a histogram of 64 bins per
// octave holds the answer to within 1.6 % in the worst case and exactly whenever the percentile falls in
// a bin holding one value (uniform and two-level maps, plateaus), which the tests rely on.
double LogHistogram::percentile(double p, double total) const {
  if (total <= 0.0) return 0.0;
  const double target = p / 100.0 * total;
  double cum = zero_.weight;
  if (cum >= target && zero_.weight > 0.0) return 0.0;
  for (const Bin& b : bins_) {
    if (b.weight <= 0.0) continue;
    if (cum + b.weight >= target) {
      if (b.lo == b.hi) return b.lo;
      const double f = std::clamp((target - cum) / b.weight, 0.0, 1.0);
      return b.lo * std::pow(b.hi / b.lo, f);
    }
    cum += b.weight;
  }
  for (std::size_t b = bins_.size(); b-- > 0;)
    if (bins_[b].weight > 0.0) return bins_[b].hi;
  return 0.0;
}

void LogHistogram::merge(const LogHistogram& o) {
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    bins_[b].weight += o.bins_[b].weight;
    bins_[b].lo = std::min(bins_[b].lo, o.bins_[b].lo);
    bins_[b].hi = std::max(bins_[b].hi, o.bins_[b].hi);
  }
  zero_.weight += o.zero_.weight;
}

double LogHistogram::total_weight() const {
  double t = zero_.weight;
  for (const Bin& b : bins_) t += b.weight;
  return t;
}

}  // namespace probe
