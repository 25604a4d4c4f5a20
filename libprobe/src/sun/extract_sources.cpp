// Extraction, stage 2: peaks and the regions grown from them (extract.h).
#include "probe/sun/extract.h"

#include "sun/extract_internal.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <mutex>

namespace probe {

using namespace extract_detail;


namespace {

// Why a cap: a map of foliage or noise can hold 10⁵ separate bright specks; only max_lights
// become lights, and the strongest sources have the brightest peaks, which come first.
constexpr std::size_t kMaxRegions = 4096;

}  // namespace

float plateau_level_units(const DefectReport& defects) {
  if (!(defects.plateau || defects.at_half_ceiling > 0) || !(defects.max_channel > 0.0)) return INFINITY;
  // Why the extra half step: a neutral pixel's luminance is its channel value times the weights'
  // sum, 1 to rounding; one more half-float step keeps every pixel of the plateau and nothing
  // that stands a step below it.
  const double clip = defects.max_channel - half_step(defects.max_channel);
  return static_cast<float>(clip - half_step(clip));
}

SearchLevels extract_detail::search_levels(const std::vector<Segment>& segments, const DefectReport& defects,
                                           const ExtractOptions& o) {
  SearchLevels v;
  const double k = o.nits_per_unit;
  // A clipped plateau (a neutral area at the file's maximum) marks a source however little it
  // stands above its sky: the camera kept only its clip level, which may be a few times the
  // circumsolar sky. Its pixels are peaks in the upper hemisphere whatever T_peak says.
  v.plateau = plateau_level_units(defects);
  v.lower_hemisphere = o.lower_hemisphere;
  for (int s = 0; s < kSegments; ++s) {
    const Segment& g = segments[s];
    v.peak[s] = g.searched && g.solid_angle_sr > 0.0 ? static_cast<float>(g.peak_threshold_nits / k) : INFINITY;
    v.floor[s] = static_cast<float>(g.min_nits / k);
  }
  return v;
}

std::vector<SourceRegion> find_sources(const LuminanceMap& map, const Layout& layout,
                                       const std::vector<Segment>& segments, const DefectReport& defects,
                                       const ExtractOptions& o) {
  const SearchLevels levels = search_levels(segments, defects, o);
  std::array<double, kSegments> cos_radius{};
  for (int s = 0; s < kSegments; ++s) cos_radius[s] = std::cos(segments[s].radius_deg * kDeg);

  // Peaks: every pixel above its segment's threshold, brightest first.
  std::vector<std::pair<float, std::int64_t>> peaks;
  std::mutex mutex;
  if (!map.sparse) {
    parallel_row_strips(map.height, o.threads, [&](int j0, int j1) {
      std::vector<std::pair<float, std::int64_t>> local;
      for (int j = j0; j < j1; ++j) {
        const std::size_t off = static_cast<std::size_t>(j) * map.width;
        for (int i = 0; i < map.width; ++i) {
          const int s = map.seg[off + i];
          if (s == kMasked) continue;
          const float y = map.y[off + i];
          if (levels.is_peak(s, y)) local.emplace_back(y, off + i);
        }
      }
      std::lock_guard<std::mutex> lock(mutex);
      peaks.insert(peaks.end(), local.begin(), local.end());
    });
  } else {
    // Only kept tiles can hold a peak (map_covers_search); the sort below fixes the order.
    map.for_each_kept_pixel([&](std::int64_t p, int s, float y) {
      if (levels.is_peak(s, y)) peaks.emplace_back(y, p);
    }, levels.lowest_peak());
  }
  std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });

  std::vector<SourceRegion> regions;
  PixelSet taken(static_cast<std::int64_t>(map.width) * map.height);
  std::vector<std::int64_t> around;
  for (const auto& [value, p] : peaks) {
    if (taken.contains(p)) continue;
    if (regions.size() == kMaxRegions) break;
    SourceRegion r;
    r.peak_x = static_cast<int>(p % map.width);
    r.peak_y = static_cast<int>(p / map.width);
    r.segment = map.segment(p);
    const bool upper = r.segment < kSegments / 2;
    r.plateau = value >= levels.plateau;
    // Why 1/1.5 of the clip level for a plateau: the pixels the disc covers in part (its rim, the
    // lens's bloom) lie between the sky and the clip; the cut's shrink (kShrink in
    // extract_cut.cpp) then gives back to the map whatever does not stand out of the ring.
    const float floor_units = levels.region_floor(r.segment, r.plateau);
    const double cos_r = cos_radius[r.segment];
    Vec3 peak_dir;
    layout.pixel_direction(r.peak_x, r.peak_y, &peak_dir);
    taken.insert(p);
    r.pixels.push_back(p);
    // Breadth first from the peak; r.pixels doubles as the queue.
    for (std::size_t head = 0; head < r.pixels.size(); ++head) {
      const std::int64_t q = r.pixels[head];
      around.clear();
      sphere_neighbours(layout, static_cast<int>(q % map.width), static_cast<int>(q / map.width), &around);
      for (const std::int64_t n : around) {
        if (taken.contains(n)) continue;
        const int s = map.segment(n);
        if (s == kMasked || !(map.lum(n) > floor_units)) continue;
        if (!o.lower_hemisphere && upper && s >= kSegments / 2) continue;
        Vec3 d;
        if (!layout.pixel_direction(static_cast<int>(n % map.width), static_cast<int>(n / map.width), &d) ||
            d.dot(peak_dir) < cos_r)
          continue;
        taken.insert(n);
        r.pixels.push_back(n);
      }
    }
    regions.push_back(std::move(r));
  }
  return regions;
}

}  // namespace probe
