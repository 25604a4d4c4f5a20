#include "probe/photometry/log_histogram.h"

#include <algorithm>
#include <cmath>

namespace probe {

LogHistogram::LogHistogram() = default;

void LogHistogram::cover(long b) {
  if (b >= first_ && b < first_ + static_cast<long>(bins_.size())) return;
  // Why a margin of four octaves: a region's values drift a little past the first ones seen,
  // and each extension copies the bins.
  constexpr long kMargin = 4 * kBinsPerOctave;
  long lo = std::max(0L, b - kMargin), hi = std::min(kBins, b + kMargin + 1);
  if (!bins_.empty()) {
    lo = std::min(lo, first_);
    hi = std::max(hi, first_ + static_cast<long>(bins_.size()));
  }
  std::vector<Bin> wider(static_cast<std::size_t>(hi - lo));
  std::copy(bins_.begin(), bins_.end(), wider.begin() + (first_ - lo));
  bins_ = std::move(wider);
  first_ = lo;
  stored_ = bins_.size();
}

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
  if (!o.bins_.empty()) {
    cover(o.first_);
    cover(o.first_ + static_cast<long>(o.bins_.size()) - 1);
  }
  for (std::size_t k = 0; k < o.bins_.size(); ++k) {
    Bin& d = bins_[static_cast<std::size_t>(o.first_ - first_) + k];
    const Bin& b = o.bins_[k];
    d.weight += b.weight;
    d.lo = std::min(d.lo, b.lo);
    d.hi = std::max(d.hi, b.hi);
  }
  zero_.weight += o.zero_.weight;
}

double LogHistogram::total_weight() const {
  double t = zero_.weight;
  for (const Bin& b : bins_) t += b.weight;
  return t;
}

}  // namespace probe
