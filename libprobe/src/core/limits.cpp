#include "probe/core/limits.h"

#include "probe/core/error.h"

namespace probe {

std::string pixel_limit_problem(std::int64_t width, std::int64_t height) {
  if (width <= 0 || height <= 0) return {};
  // Why the division: width × height itself may overflow 64 bits for hostile headers.
  if (width <= kMaxPixels / height) return {};
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const bool fits = width <= INT64_MAX / height;
  return "a " + size + " image (" + (fits ? std::to_string(width * height) : std::string("over 2^63")) +
         " pixels) is more than the limit of " + std::to_string(kMaxPixels) + " pixels";
}

void check_output_size(std::int64_t width, std::int64_t height, const std::string& option) {
  const std::string problem = pixel_limit_problem(width, height);
  if (!problem.empty()) throw UsageError(option + ": " + problem);
}

}  // namespace probe
