// Progress of long work: the pipelines report units done of a total, with a label, to a sink the
// caller gives (libprobe never prints; the tools draw it on stderr, apps/common/progress_bar.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace probe {

// One report: `done` of `total` units ("rows", "tiles", "MB") of the work called `label`.
struct ProgressTick {
  const std::string& label;
  const char* unit;
  std::int64_t done;
  std::int64_t total;
};

// Where reports go; empty: nobody listens. Called from one thread at a time.
using Progress = std::function<void(const ProgressTick&)>;

// Counts the units of one piece of work and reports each step to a sink, if there is one.
class ProgressCounter {
 public:
  ProgressCounter(const Progress& sink, std::string label, const char* unit, std::int64_t total);
  // n more units done (done is capped at the total).
  void advance(std::int64_t n);
  std::int64_t done() const { return done_; }

 private:
  const Progress& sink_;
  std::string label_;
  const char* unit_;
  std::int64_t total_;
  std::int64_t done_ = 0;
};

}  // namespace probe
