// The terminal side of probe/core/progress.h: one line on stderr, rewritten in place with \r —
// label, percentage, rate in the work's unit and time left — at most ten times a second, ended
// with a newline. The tools that take --progress / --no-progress build one in their main.
#pragma once

#include "probe/core/progress.h"

#include <cstdint>
#include <functional>
#include <ostream>
#include <streambuf>
#include <string>

namespace probe::cli {

// The line without its leading \r: "TOOL: LABEL  42% 1.23e+03 rows/s 0:05 left". rate ≤ 0 (not
// yet known) shows neither rate nor time left.
std::string format_progress(const std::string& tool, const ProgressTick& tick, double rate_per_s);

// "0:05", "12:34", "1:02:03".
std::string format_duration(double seconds);

class ProgressBar {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic
  // Draws on os when `enabled`; clock defaults to std::chrono::steady_clock. An enabled bar
  // breaks its line before each diagnostic (set_before_diagnostic) while it lives.
  ProgressBar(std::ostream& os, std::string tool, bool enabled, Clock clock = {});
  // end()
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Redraws unless the last drawing is less than 0.1 s old (the first report is always drawn);
  // the rate is over the work of this label so far.
  void update(const ProgressTick& tick);
  // The sink for libprobe: empty when not enabled (nothing is reported, nothing drawn).
  Progress sink();
  // Draws the last report (the throttle may have skipped it) and ends the line with a newline,
  // if anything was reported since the last end.
  void end();
  // Ends the line drawn so far (a diagnostic follows); the next report draws a new one.
  void break_line();

 private:
  void draw(double now);

  std::ostream& os_;
  std::string tool_;
  bool enabled_;
  Clock clock_;
  std::string label_, unit_;   // the last report
  std::int64_t done_ = 0, total_ = 0;
  double label_start_ = 0.0;   // when the label's work began, for its rate
  std::int64_t label_first_done_ = 0;
  double last_draw_ = 0.0;
  bool pending_ = false;       // reported since the last end()
  bool drawn_ = false;         // something is on the line
  std::size_t width_ = 0;      // the longest line on it (shorter ones are padded over it)
};

// Standard output for a tool whose pipeline writes results while its bar lives (probe-range's
// rows, probe-render-sphere's report): when standard output is a terminal, each write first ends
// the progress line (ProgressBar::end()), so that a result never lands on it; otherwise
// stream() is std::cout itself. Lives inside the bar's lifetime.
class ResultsOut {
 public:
  explicit ResultsOut(ProgressBar& bar);
  std::ostream& stream();

 private:
  class EndingBuf : public std::streambuf {
   public:
    EndingBuf(std::streambuf* target, ProgressBar* bar) : target_(target), bar_(bar) {}

   protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;
    int sync() override { return target_->pubsync(); }

   private:
    std::streambuf* target_;
    ProgressBar* bar_;
  };
  bool ending_;
  EndingBuf buf_;
  std::ostream os_;
};

}  // namespace probe::cli
