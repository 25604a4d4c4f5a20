#include "io/exr_strip.h"

#include <algorithm>

namespace probe {

int exr_strip_rows(int block, int width) {
  constexpr double kMaxStripBytes = 24.0 * 1024 * 1024;
  const int by_bytes = static_cast<int>(kMaxStripBytes / (12.0 * std::max(1, width)));
  const int cap = std::max(block, by_bytes / block * block);
  return std::min(std::max(64, 8 * block), cap);
}

}  // namespace probe
