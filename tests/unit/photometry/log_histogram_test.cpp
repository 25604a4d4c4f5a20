#include "probe/photometry/log_histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace probe {
namespace {

// The bin by its definition (64 bins per octave from 2^kMinExp), through frexp: what the bit
// arithmetic of LogHistogram::bin must reproduce exactly.
long reference_bin(double l) {
  if (!(l > 0.0)) return -1;
  int e = 0;
  const double f = std::frexp(l, &e);  // l = f · 2^e, f in [0.5, 1)
  const long b = static_cast<long>(e - 1 - LogHistogram::kMinExp) * LogHistogram::kBinsPerOctave +
                 static_cast<long>((2.0 * f - 1.0) * LogHistogram::kBinsPerOctave);
  const long last = static_cast<long>(LogHistogram::kMaxExp - LogHistogram::kMinExp) * LogHistogram::kBinsPerOctave - 1;
  return std::clamp(b, 0L, last);
}

TEST(LogHistogram, BinIsFrexpsOverTheWholeDoubleRange) {
  const LogHistogram h;
  const long last = static_cast<long>(LogHistogram::kMaxExp - LogHistogram::kMinExp) * LogHistogram::kBinsPerOctave - 1;
  // Bin edges and their neighbours, the range's ends, subnormals, and the values beyond.
  for (int e = -1074; e <= 1023; ++e)
    for (int k = 0; k < 64; ++k) {
      const double edge = std::ldexp(1.0 + k / 64.0, e);
      for (double v : {edge, std::nextafter(edge, 0.0), std::nextafter(edge, 1e308)})
        ASSERT_EQ(h.bin(v), reference_bin(v)) << v;
    }
  for (double v : {0.0, -0.0, -1.0, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
    EXPECT_EQ(h.bin(v), -1) << v;
  EXPECT_EQ(h.bin(std::numeric_limits<double>::denorm_min()), 0);
  EXPECT_EQ(h.bin(std::numeric_limits<double>::max()), last);
  EXPECT_EQ(h.bin(std::numeric_limits<double>::infinity()), last);
  // Luminances as the passes make them: weighted sums of float channels.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> octave(-30.0, 30.0);
  for (int n = 0; n < 200000; ++n) {
    const double v = static_cast<float>(std::exp2(octave(rng))) * 0.7152;
    ASSERT_EQ(h.bin(v), reference_bin(v)) << v;
  }
}

TEST(LogHistogram, PercentilesOfKnownWeights) {
  LogHistogram h;
  // Three values with weights 1, 2, 1 and 1 of zeros: 20 %, 40 %, 20 %, 20 % of the total.
  h.add(0.0, 1.0);
  h.add(3.0, 1.0);
  h.add(100.0, 2.0);
  h.add(5000.0, 1.0);
  EXPECT_DOUBLE_EQ(h.total_weight(), 5.0);
  EXPECT_EQ(h.percentile(10.0, 5.0), 0.0);    // among the zeros
  EXPECT_EQ(h.percentile(30.0, 5.0), 3.0);    // a bin of one value is exact
  EXPECT_EQ(h.percentile(50.0, 5.0), 100.0);
  EXPECT_EQ(h.percentile(99.0, 5.0), 5000.0);
  LogHistogram other;
  other.add(7.0, 5.0);
  h.merge(other);
  EXPECT_DOUBLE_EQ(h.total_weight(), 10.0);
  EXPECT_EQ(h.percentile(50.0, 10.0), 7.0);  // 1 + 1 of 10 below it, 5 in it
}

TEST(LogHistogram, StoredBinsGrowBothWaysAndMergeDisjointRanges) {
  // Values far apart, the later ones below and above the first, then a merge with a histogram
  // whose values lie outside both ends: every percentile lands on a bin of one value.
  LogHistogram a;
  a.add(1.0, 1.0);
  a.add(std::ldexp(1.0, -79), 1.0);  // the lowest octave
  a.add(std::ldexp(1.0, 79), 1.0);   // the highest
  LogHistogram b;
  b.add(std::ldexp(1.0, -100), 1.0);  // below the range: bin 0
  b.add(1e300, 1.0);                  // above it: the last bin
  a.merge(b);
  EXPECT_DOUBLE_EQ(a.total_weight(), 5.0);
  EXPECT_EQ(a.percentile(10.0, 5.0), std::ldexp(1.0, -100));
  EXPECT_EQ(a.percentile(50.0, 5.0), 1.0);
  EXPECT_EQ(a.percentile(100.0, 5.0), 1e300);
  LogHistogram empty;
  a.merge(empty);
  EXPECT_DOUBLE_EQ(a.total_weight(), 5.0);
  EXPECT_EQ(empty.percentile(50.0, 1.0), 0.0);
}

}  // namespace
}  // namespace probe
