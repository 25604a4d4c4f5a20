// Private to libprobe: pieces the extraction's stages share.
#pragma once

#include "probe/core/layout.h"
#include "probe/core/math.h"

#include <cstdint>
#include <vector>

namespace probe::extract_detail {

constexpr int kSectors = 8;        // 45° of azimuth each
constexpr int kSegments = 32;      // 2 bands × 8 sectors per hemisphere; upper first
constexpr std::uint8_t kMasked = 255;

// Segment of map azimuth az ∈ (−180, 180] and elevation el ∈ [−90, 90] (degrees).
int segment_index(double azimuth_deg, double elevation_deg);
// Segment of a pixel's representative direction.
int segment_of(const Vec3& d);

// LuminanceMap::chroma codes: c/y → code and back (0 for c ≤ 0).
std::uint8_t chroma_code(double c, double y);
double chroma_ratio(std::uint8_t code);

// A set of pixels of one map as a bitmap (16 MB for a 16k × 8k map).
class PixelSet {
 public:
  explicit PixelSet(std::int64_t n) : bits_((n + 63) / 64, 0) {}
  bool contains(std::int64_t p) const { return (bits_[p >> 6] >> (p & 63)) & 1u; }
  void insert(std::int64_t p) { bits_[p >> 6] |= std::uint64_t{1} << (p & 63); }
  void erase(std::int64_t p) { bits_[p >> 6] &= ~(std::uint64_t{1} << (p & 63)); }

 private:
  std::vector<std::uint64_t> bits_;
};

}  // namespace probe::extract_detail
