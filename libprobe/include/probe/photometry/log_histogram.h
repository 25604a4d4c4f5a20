// A log-spaced histogram of luminance weighted by solid angle, for percentiles of a probe's
// regions without holding its pixels (probe-range's statistics, the extraction's segment levels).
#pragma once

#include <vector>

namespace probe {

// 64 bins per octave over 2^−80 … 2^80; each bin keeps its extreme values so that a percentile
// falling in a bin of one value is exact.
class LogHistogram {
 public:
  static constexpr int kBinsPerOctave = 64;
  static constexpr int kMinExp = -80, kMaxExp = 80;
  LogHistogram();
  long bin(double l) const;  // −1 for l ≤ 0
  void add(long bin, double l, double omega);
  void add(double l, double omega) { add(bin(l), l, omega); }
  void merge(const LogHistogram& other);
  // The value below which fraction p/100 of `total` weight lies (total: the weight added,
  // zeros included).
  double percentile(double p, double total) const;
  double total_weight() const;

 private:
  std::vector<double> weight_, lo_, hi_;
  double zero_weight_ = 0;
};

}  // namespace probe
