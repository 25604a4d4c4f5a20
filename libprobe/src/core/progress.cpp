#include "probe/core/progress.h"

#include <algorithm>
#include <utility>

namespace probe {

ProgressCounter::ProgressCounter(const Progress& sink, std::string label, const char* unit, std::int64_t total)
    : sink_(sink), label_(std::move(label)), unit_(unit), total_(std::max<std::int64_t>(total, 0)) {}

void ProgressCounter::advance(std::int64_t n) {
  done_ = std::min(total_, done_ + std::max<std::int64_t>(n, 0));
  if (sink_) sink_(ProgressTick{label_, unit_, done_, total_});
}

}  // namespace probe
