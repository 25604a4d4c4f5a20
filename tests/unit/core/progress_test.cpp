#include "probe/core/progress.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace probe {
namespace {

TEST(ProgressCounter, ReportsEveryStepCappedAtTheTotal) {
  std::vector<std::int64_t> done;
  const Progress sink = [&](const ProgressTick& t) {
    EXPECT_EQ(t.label, "reading a.exr");
    EXPECT_STREQ(t.unit, "rows");
    EXPECT_EQ(t.total, 10);
    done.push_back(t.done);
  };
  ProgressCounter c(sink, "reading a.exr", "rows", 10);
  c.advance(4);
  c.advance(4);
  c.advance(4);  // past the total: a strip rounded up
  EXPECT_EQ(done, (std::vector<std::int64_t>{4, 8, 10}));
  EXPECT_EQ(c.done(), 10);
}

TEST(ProgressCounter, WithoutASinkItOnlyCounts) {
  const Progress none;
  ProgressCounter c(none, "x", "rows", 3);
  c.advance(2);
  EXPECT_EQ(c.done(), 2);
}

}  // namespace
}  // namespace probe
