#include "probe/core/limits.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace probe {
namespace {

TEST(Limits, PixelLimitNamesTheSizeAndTheLimit) {
  EXPECT_EQ(pixel_limit_problem(16384, 8192), "");  // the 16k probes the limit is for
  EXPECT_EQ(pixel_limit_problem(std::int64_t{1} << 14, std::int64_t{1} << 14), "");
  EXPECT_EQ(pixel_limit_problem(65536, 65536),
            "a 65536x65536 image (4294967296 pixels) is more than the limit of 268435456 pixels");
  EXPECT_EQ(pixel_limit_problem(kMaxPixels, 1), "");
  EXPECT_NE(pixel_limit_problem(kMaxPixels + 1, 1), "");
  // Products beyond 64 bits are named, not overflowed.
  EXPECT_NE(pixel_limit_problem(INT64_MAX, INT64_MAX).find("over 2^63"), std::string::npos);
  EXPECT_EQ(pixel_limit_problem(0, 5), "");  // left to the callers' own checks
}

}  // namespace
}  // namespace probe
