#include "progress_bar.h"

#include "tool.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <ostream>
#include <utility>

namespace probe::cli {
namespace {

// Why 0.1 s: ten redraws a second reads as smooth and costs nothing against strips of rows.
constexpr double kMinRedrawSeconds = 0.1;

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string format_rate(double rate) {
  char buf[32];
  if (rate >= 100.0) std::snprintf(buf, sizeof buf, "%.0f", rate);
  else std::snprintf(buf, sizeof buf, "%.3g", rate);
  return buf;
}

}  // namespace

std::string format_duration(double seconds) {
  const long s = seconds > 0.0 ? static_cast<long>(std::ceil(seconds)) : 0;
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

std::string format_progress(const std::string& tool, const ProgressTick& t, double rate) {
  const int pct = t.total > 0 ? static_cast<int>(100 * t.done / t.total) : 100;
  std::string line = tool + ": " + t.label + " " + std::to_string(pct) + "%";
  if (rate > 0.0) {
    line += " " + format_rate(rate) + " " + t.unit + "/s";
    if (t.done < t.total) line += " " + format_duration(static_cast<double>(t.total - t.done) / rate) + " left";
  }
  return line;
}

ProgressBar::ProgressBar(std::ostream& os, std::string tool, bool enabled, Clock clock)
    : os_(os), tool_(std::move(tool)), enabled_(enabled), clock_(clock ? std::move(clock) : Clock(steady_seconds)) {
  if (enabled_) set_before_diagnostic([this] { break_line(); });
}

ProgressBar::~ProgressBar() {
  end();
  if (enabled_) set_before_diagnostic({});
}

void ProgressBar::update(const ProgressTick& t) {
  if (!enabled_) return;
  const double now = clock_();
  if (!pending_ || t.label != label_) {
    label_ = t.label;
    label_start_ = now;
    label_first_done_ = t.done;
  }
  unit_ = t.unit;
  done_ = t.done;
  total_ = t.total;
  pending_ = true;
  if (drawn_ && now - last_draw_ < kMinRedrawSeconds) return;
  draw(now);
}

void ProgressBar::draw(double now) {
  const double elapsed = now - label_start_;
  const double rate = elapsed > 0.0 ? static_cast<double>(done_ - label_first_done_) / elapsed : 0.0;
  std::string line = format_progress(tool_, ProgressTick{label_, unit_.c_str(), done_, total_}, rate);
  const std::size_t len = line.size();
  if (len < width_) line.append(width_ - len, ' ');  // over the rest of a longer line
  width_ = std::max(width_, len);
  os_ << '\r' << line << std::flush;
  last_draw_ = now;
  drawn_ = true;
}

Progress ProgressBar::sink() {
  if (!enabled_) return {};
  return [this](const ProgressTick& t) { update(t); };
}

void ProgressBar::break_line() {
  if (!drawn_) return;
  os_ << '\n' << std::flush;
  drawn_ = false;
  width_ = 0;
}

void ProgressBar::end() {
  if (!pending_) return;
  draw(clock_());  // the last state, which the throttle may have skipped
  os_ << '\n' << std::flush;
  pending_ = drawn_ = false;
  width_ = 0;
}

ResultsOut::ResultsOut(ProgressBar& bar)
    : ending_(::isatty(STDOUT_FILENO) != 0), buf_(std::cout.rdbuf(), &bar), os_(&buf_) {}

std::ostream& ResultsOut::stream() { return ending_ ? os_ : std::cout; }

ResultsOut::EndingBuf::int_type ResultsOut::EndingBuf::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  bar_->end();
  return target_->sputc(traits_type::to_char_type(c));
}

std::streamsize ResultsOut::EndingBuf::xsputn(const char* s, std::streamsize n) {
  bar_->end();
  return target_->sputn(s, n);
}

}  // namespace probe::cli
