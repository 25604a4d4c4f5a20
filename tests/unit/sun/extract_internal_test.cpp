// The extraction's private pieces (libprobe/src/sun/extract_internal.h).
#include "sun/extract_internal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace probe::extract_detail {
namespace {

// The code by its definition: 128 + 32 log2(c / y) rounded to the nearest integer, within
// [0, 255]; 0 when c or y is not positive.
int reference_code(double c, double y) {
  if (!(c > 0.0) || !(y > 0.0)) return 0;
  const double v = std::floor(128.5 + 32.0 * std::log2(static_cast<float>(c / y)));
  return static_cast<int>(std::clamp(v, 0.0, 255.0));
}

TEST(ChromaCode, MatchesTheDefinitionAwayFromRoundingEdges) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> octave(-20.0, 20.0);
  int compared = 0;
  for (int n = 0; n < 200000; ++n) {
    const double y = std::exp2(octave(rng)), c = y * std::exp2(octave(rng) / 2.0);
    const double exact = 128.5 + 32.0 * std::log2(static_cast<float>(c / y));
    // Why 0.01: fast_log2 is within 1e-4 of log2, i.e. 0.0032 of a code; nearer an edge the
    // two may round apart.
    if (std::fabs(exact - std::round(exact)) < 0.01) continue;
    ASSERT_EQ(chroma_code(c, y), reference_code(c, y)) << c << " / " << y;
    ++compared;
  }
  EXPECT_GT(compared, 190000);
}

TEST(ChromaCode, NonPositiveAndNonFiniteGiveZero) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (double c : {0.0, -1.0, nan}) EXPECT_EQ(chroma_code(c, 1.0), 0) << c;
  for (double y : {0.0, -1.0, nan}) EXPECT_EQ(chroma_code(1.0, y), 0) << y;
  EXPECT_EQ(chroma_code(1e-30, 1.0), 0);   // far below 1/16: the lowest code
  EXPECT_EQ(chroma_code(1.0, 1.0), 128);   // grey
  EXPECT_EQ(chroma_code(2.0, 1.0), 160);   // an octave redder
  EXPECT_EQ(chroma_code(inf, 1.0), 255);   // clamped at the top
  EXPECT_EQ(chroma_code(1e30, 1.0), 255);
  EXPECT_DOUBLE_EQ(chroma_ratio(160), 2.0);
  EXPECT_EQ(chroma_ratio(0), 0.0);
}

}  // namespace
}  // namespace probe::extract_detail
