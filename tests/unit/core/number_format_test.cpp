// Number formatting shared by the library and the tools: printf's own rules, and no "-0".
#include "probe/core/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace probe {
namespace {

TEST(Format, FixedNeverPrintsMinusZero) {
  EXPECT_EQ(format_fixed(1.23456, 2), "1.23");
  EXPECT_EQ(format_fixed(-1.235, 1), "-1.2");
  EXPECT_EQ(format_fixed(-0.0, 3), "0.000");
  EXPECT_EQ(format_fixed(-0.0004, 3), "0.000");  // rounds to zero: no sign
  EXPECT_EQ(format_fixed(-0.0006, 3), "-0.001");
  EXPECT_EQ(format_fixed(12.5, 0), "12");  // printf rounds half to even
  EXPECT_EQ(format_fixed(1e80, 1).size(), 83u);   // 81 digits, ".0": no fixed buffer cuts it
  EXPECT_EQ(format_fixed(-1e80, 0).substr(0, 2), "-1");
}

TEST(Format, SignificantDigitsAndRounding) {
  EXPECT_EQ(format_sig(13251.94, 6), "13251.9");
  EXPECT_EQ(format_sig(7.5432e-5, 3), "7.54e-05");
  EXPECT_EQ(round_sig6(179.00000001), 179.0);
  EXPECT_EQ(round_sig6(0.1234567), 0.123457);
  EXPECT_EQ(round_sig6(0.0), 0.0);
  EXPECT_TRUE(std::isnan(round_sig6(std::nan(""))));
}

TEST(Format, ShortestReadsBackExactly) {
  for (double v : {0.1, 1.0 / 3.0, 179.0, 6.02214076e23, -2.5e-300, std::numeric_limits<double>::max()})
    EXPECT_EQ(std::stod(format_shortest(v)), v) << format_shortest(v);
  EXPECT_EQ(format_shortest(0.1), "0.1");
}

}  // namespace
}  // namespace probe
