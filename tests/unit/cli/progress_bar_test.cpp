// The tools' progress line (apps/common/progress_bar.h), drawn into a string with a fake clock.
#include "progress_bar.h"

#include "tool.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace probe::cli {
namespace {

ProgressTick tick(const std::string& label, std::int64_t done, std::int64_t total) {
  return ProgressTick{label, "rows", done, total};
}

TEST(ProgressLine, LabelPercentageRateAndTimeLeft) {
  const std::string label = "reading a.exr";
  EXPECT_EQ(format_progress("probe-range", tick(label, 0, 2048), 0.0), "probe-range: reading a.exr 0%");
  EXPECT_EQ(format_progress("probe-range", tick(label, 1024, 2048), 512.0),
            "probe-range: reading a.exr 50% 512 rows/s 0:02 left");
  EXPECT_EQ(format_progress("probe-range", tick(label, 2048, 2048), 2.5), "probe-range: reading a.exr 100% 2.5 rows/s");
  EXPECT_EQ(format_duration(0.2), "0:01");  // rounded up: never "0:00 left" with work left
  EXPECT_EQ(format_duration(754), "12:34");
  EXPECT_EQ(format_duration(3723), "1:02:03");
}

class ProgressBarTest : public ::testing::Test {
 protected:
  double now = 100.0;
  std::ostringstream os;
  ProgressBar bar{os, "probe-range", true, [this] { return now; }};
  const std::string label = "1/2 a.exr";
};

TEST_F(ProgressBarTest, AtMostTenRedrawsASecondAndTheLastStateAtTheEnd) {
  for (int i = 1; i <= 100; ++i) {  // 100 reports over one second
    bar.update(tick(label, i, 100));
    now += 0.01;
  }
  const std::string drawn = os.str();
  std::size_t redraws = 0;
  for (char ch : drawn) redraws += ch == '\r';
  // Why 11: the first report, then one per 0.1 s of the following second.
  EXPECT_LE(redraws, 11u);
  EXPECT_GE(redraws, 9u);
  bar.end();
  const std::string all = os.str();
  ASSERT_EQ(all.back(), '\n');
  const std::size_t last = all.rfind('\r');
  EXPECT_EQ(all.substr(last + 1, std::string("probe-range: 1/2 a.exr 100%").size()), "probe-range: 1/2 a.exr 100%");
  bar.end();  // a second end draws nothing more
  EXPECT_EQ(os.str(), all);
}

TEST_F(ProgressBarTest, TheRateIsTheLabelsOwnAndShorterLinesAreBlankedOver) {
  bar.update(tick(label, 0, 1000));
  now += 1.0;
  bar.update(tick(label, 500, 1000));
  EXPECT_NE(os.str().find("50% 500 rows/s 0:01 left"), std::string::npos) << os.str();
  now += 1.0;
  const std::string next = "2/2 b.exr";
  bar.update(tick(next, 0, 10));  // a new file: its rate starts again
  const std::string all = os.str();
  const std::string last = all.substr(all.rfind('\r') + 1);
  EXPECT_EQ(last.find("rows/s"), std::string::npos) << last;
  EXPECT_EQ(last.rfind("probe-range: 2/2 b.exr 0%", 0), 0u);
  EXPECT_EQ(last.size(), std::string("probe-range: 1/2 a.exr 50% 500 rows/s 0:01 left").size());  // padded
}

TEST_F(ProgressBarTest, ADiagnosticStartsOnALineOfItsOwnAndTheNextReportDrawsAgain) {
  bar.update(tick(label, 10, 100));
  now += 0.01;
  set_verbosity(/*quiet=*/false, /*verbose=*/true);
  note("a note between two reports");  // goes to stderr; the bar's line ends first
  EXPECT_EQ(os.str().back(), '\n');
  bar.update(tick(label, 20, 100));  // within 0.1 s, but the line is new
  EXPECT_NE(os.str().rfind("\rprobe-range: 1/2 a.exr 20%"), std::string::npos) << os.str();
  set_verbosity(false, false);
}

TEST(ProgressBar, DisabledDrawsNothingAndGivesNoSink) {
  std::ostringstream os;
  {
    ProgressBar bar(os, "probe-range", false, [] { return 0.0; });
    EXPECT_FALSE(bar.sink());
    bar.update(ProgressTick{"x", "rows", 1, 2});
  }
  EXPECT_EQ(os.str(), "");
}

}  // namespace
}  // namespace probe::cli
