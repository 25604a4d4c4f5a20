// Private to libprobe: pieces the extraction's stages share.
#pragma once

#include "probe/core/layout.h"
#include "probe/core/math.h"
#include "probe/sun/extract.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace probe::extract_detail {

constexpr int kSectors = 8;        // 45° of azimuth each
constexpr int kSegments = 32;      // 2 bands × 8 sectors per hemisphere; upper first
constexpr std::uint8_t kMasked = 255;

// Segment of map azimuth az ∈ (−180, 180] and elevation el ∈ [−90, 90] (degrees).
int segment_index(double azimuth_deg, double elevation_deg);
// Segment of a pixel's representative direction.
int segment_of(const Vec3& d);

// log2 of a positive normal float to ~1e-4: its exponent plus log2 of the mantissa m ∈ [1, 2)
// from a quartic for ln m (exact at m = 1, ln 2 at m = 2) times 1/ln 2. Why: std::log2 and
// lround made the codes 30 % of probe-range's time on a 16k probe, for a result quantised to
// 1/32 of an octave.
inline float fast_log2(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const float exponent = static_cast<float>(static_cast<int>((bits >> 23) & 255u) - 127);
  bits = (bits & 0x7fffffu) | 0x3f800000u;  // mantissa m in [1, 2)
  float m;
  std::memcpy(&m, &bits, sizeof m);
  const float ln_m = -1.7417939f + (2.8212026f + (-1.4699568f + (0.44717955f - 0.056570851f * m) * m) * m) * m;
  return exponent + 1.44269504f * ln_m;
}

// LuminanceMap::chroma codes: c/y → code and back (0 for c ≤ 0). Inline and without early
// returns: the source map codes every kept pixel (a fifth of probe-range's time on a 2k probe).
inline std::uint8_t chroma_code(double c, double y) {
  const float ratio = static_cast<float>(c / y);
  // Below 1/65536 the code is 0 anyway (below 1/16); the test keeps fast_log2 off denormals.
  const bool coded = y > 0.0 && c > 0.0 && ratio >= 1.0f / 65536.0f;
  const float code = 128.5f + 32.0f * fast_log2(std::min(ratio, 65536.0f));
  return coded ? static_cast<std::uint8_t>(std::clamp(code, 0.0f, 255.0f)) : 0;
}
double chroma_ratio(std::uint8_t code);

// The search's levels in pixel units, shared by find_sources and map_covers_search (which must
// agree on what a peak is and how far down its region reaches).
struct SearchLevels {
  std::array<float, kSegments> peak{};   // T_peak of each segment (∞ where not searched)
  std::array<float, kSegments> floor{};  // T_min of each segment
  float plateau = INFINITY;              // plateau_level_units
  bool lower_hemisphere = false;
  // A peak: above its segment's T_peak, or at the plateau in a hemisphere searched.
  bool is_peak(int s, float y) const {
    return y > peak[s] || (y >= plateau && (s < kSegments / 2 || lower_hemisphere));
  }
  // The least luminance a region grown from a peak of segment s takes; a plateau's region (its
  // peak at the plateau) also takes what stands above 1/1.5 of the plateau.
  float region_floor(int s, bool plateau_peak) const {
    return plateau_peak ? std::min(floor[s], plateau / 1.5f) : floor[s];
  }
  // Below this no pixel is a peak.
  float lowest_peak() const {
    float lowest = plateau;
    for (float v : peak) lowest = std::min(lowest, v);
    return lowest;
  }
};
SearchLevels search_levels(const std::vector<Segment>& segments, const DefectReport& defects,
                           const ExtractOptions& o);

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
