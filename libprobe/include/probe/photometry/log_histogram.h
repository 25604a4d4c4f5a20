// A log-spaced histogram of luminance weighted by solid angle, for percentiles of a probe's
// regions without holding its pixels (probe-range's statistics, the extraction's segment levels).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace probe {

// 64 bins per octave over 2^−80 … 2^80; each bin keeps its extreme values so that a percentile
// falling in a bin of one value is exact. Only the bins between the lowest and the highest value
// added are stored (with a margin), so that a histogram costs what its values span: an image
// region spans a few tens of octaves of the 160.
class LogHistogram {
 public:
  static constexpr int kBinsPerOctave = 64;
  static constexpr int kMinExp = -80, kMaxExp = 80;
  LogHistogram();
  long bin(double l) const;  // −1 for l ≤ 0
  void add(long b, double l, double omega) {
    if (b < 0) {
      zero_.weight += omega;
      return;
    }
    if (static_cast<unsigned long>(b - first_) >= stored_) cover(b);
    bins_[static_cast<std::size_t>(b - first_)].add(l, omega);
  }
  void add(double l, double omega) { add(bin(l), l, omega); }
  void merge(const LogHistogram& other);
  // The value below which fraction p/100 of `total` weight lies (total: the weight added,
  // zeros included).
  double percentile(double p, double total) const;
  double total_weight() const;

 private:
  // A bin's weight and the extremes of its values.
  struct Bin {
    double weight = 0.0, lo = 1e300, hi = 0.0;
    void add(double l, double omega) {
      weight += omega;
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
  };
  static constexpr long kBins = static_cast<long>(kMaxExp - kMinExp) * kBinsPerOctave;
  // Extends the bins stored to hold bin b.
  void cover(long b);
  // Why one array of triples: a pixel touches one bin's weight and both extremes, so they
  // share a cache line (the streaming passes add every pixel of a 16k probe).
  std::vector<Bin> bins_;  // bins first_ … first_ + stored_ − 1
  long first_ = 0;
  unsigned long stored_ = 0;  // bins_.size(), kept apart: the per-pixel test needs no division
  Bin zero_;  // the values ≤ 0 (its weight only is read)
};

// Inline: called for every pixel. l = 2^(E − 1023) · (1 + M / 2^52) for a normal double with
// biased exponent E and mantissa M; its octave is E − 1023 and its 1/64 of the octave the top
// six bits of M: the bin frexp would give ((2f − 1) · 64 = M / 2^46 exactly) in a few bit
// operations. Subnormals (E = 0) fall below 2^kMinExp, into bin 0, like every value there.
inline long LogHistogram::bin(double l) const {
  if (!(l > 0.0)) return -1;
  std::uint64_t bits;
  std::memcpy(&bits, &l, sizeof bits);
  const long biased = static_cast<long>(bits >> 52);  // the sign bit is 0: l > 0
  if (biased == 2047) return kBins - 1;  // +Inf
  const long b = (biased - 1023 - kMinExp) * kBinsPerOctave + static_cast<long>((bits >> 46) & 63u);
  return std::clamp(b, 0L, kBins - 1);
}

}  // namespace probe
