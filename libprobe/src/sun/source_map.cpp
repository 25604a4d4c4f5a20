// The source search's map without every pixel: SourceMapBuilder and map_covers_search (extract.h).
#include "probe/sun/extract.h"

#include "sun/extract_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

namespace probe {

using namespace extract_detail;

namespace {

constexpr int T = LuminanceMap::kTile;

}  // namespace

struct SourceMapBuilder::State {
  const Layout& layout;
  std::array<double, 3> w;
  bool chroma;
  bool dense;           // not lat-long: the whole map, as luminance_rows makes it
  LuminanceMap map;
  std::size_t max_slots = 0;
  int tiles_y = 0;
  std::vector<float> tile_max;  // every tile's largest luminance, row-major
  // The pixels of the last two tile rows until their tiles are decided: luminance as stored,
  // and for the chroma codes (made only for the tiles kept: they were a quarter of the pass)
  // the luminance in double, R and B.
  std::vector<float> band_y[2];
  std::vector<double> band_l[2];
  std::vector<float> band_r[2], band_b[2];
  // The kept tiles by their need (the largest luminance around them), lowest first.
  std::priority_queue<std::pair<float, std::int32_t>, std::vector<std::pair<float, std::int32_t>>,
                      std::greater<std::pair<float, std::int32_t>>>
      kept;
  std::vector<std::int32_t> free_slots;
  std::array<int, kSectors + 1> sector_start{};  // the first column of each sector (column_sector), and the width
  std::int32_t slots = 0;

  State(const Layout& l, const std::array<double, 3>& weights, bool c) : layout(l), w(weights), chroma(c) {}

  // Calls f(tx) for every tile column holding a column of [c0, c1] (wrapped round the seam).
  template <typename F>
  void tile_columns(int c0, int c1, F f) const {
    const int width = map.width;
    for (int c = c0; c <= c1;) {
      const int cm = ((c % width) + width) % width;
      const int tx = cm / T;
      f(tx);
      c += std::min((tx + 1) * T, width) - cm;
    }
  }

  // Tile row ty's tiles: those near a pixel above the level are kept. Why these neighbours:
  // a region's ring reaches 6 pixels beyond it (extract_cut.cpp, kRingLayersMax), fewer than
  // a tile, across the seam and, near a pole, across it to the same rows half way round
  // (sphere_neighbours). The relation is symmetric, so a tile is kept whenever a tile it
  // neighbours holds a pixel above the level.
  void decide(int ty) {
    const int tx_n = map.tiles_x;
    const int width = map.width, half = width / 2;
    auto pole_row = [&](int r) { return r <= 1 || r >= tiles_y - 2; };
    const std::vector<float>& by = band_y[ty % 2];
    const std::vector<double>& bl = band_l[ty % 2];
    const std::vector<float>&br = band_r[ty % 2], &bb = band_b[ty % 2];
    for (int tx = 0; tx < tx_n; ++tx) {
      const int a0 = tx * T, a1 = std::min(width, a0 + T);
      float need = -INFINITY;
      for (int r = std::max(0, ty - 1); r <= std::min(tiles_y - 1, ty + 1); ++r) {
        const float* row = tile_max.data() + static_cast<std::size_t>(r) * tx_n;
        tile_columns(a0 - T, a1 - 1 + T, [&](int c) { need = std::max(need, row[c]); });
        if (pole_row(ty) && pole_row(r))
          tile_columns(a0 + half - T, a1 - 1 + half + T, [&](int c) { need = std::max(need, row[c]); });
      }
      if (!(need > map.kept_above)) continue;
      std::int32_t slot;
      if (!free_slots.empty()) {
        slot = free_slots.back();
        free_slots.pop_back();
      } else {
        slot = slots++;
        map.tile_y.resize(static_cast<std::size_t>(slots) * T * T);
        if (chroma) map.tile_chroma.resize(static_cast<std::size_t>(slots) * 2 * T * T);
        map.slot_peak.resize(static_cast<std::size_t>(slots));
      }
      const std::size_t tile = static_cast<std::size_t>(ty) * tx_n + tx;
      map.tile_slot[tile] = slot;
      map.slot_peak[static_cast<std::size_t>(slot)] = tile_max[tile];
      const int rows = std::min(T, map.height - ty * T);
      for (int k = 0; k < rows; ++k) {
        const std::size_t src = static_cast<std::size_t>(k) * width + a0;
        const std::size_t dst = static_cast<std::size_t>(slot) * T * T + static_cast<std::size_t>(k) * T;
        std::copy(by.begin() + src, by.begin() + src + (a1 - a0), map.tile_y.begin() + dst);
        if (chroma)
          for (int i = 0; i < a1 - a0; ++i) {
            // As luminance_rows makes them (extract_map.cpp), from the same numbers.
            map.tile_chroma[2 * (dst + i)] = chroma_code(br[src + i], bl[src + i]);
            map.tile_chroma[2 * (dst + i) + 1] = chroma_code(bb[src + i], bl[src + i]);
          }
      }
      kept.emplace(need, static_cast<std::int32_t>(tile));
    }
    // Over the budget: the level rises to the lowest need kept, and every tile at it goes.
    while (kept.size() > max_slots) {
      map.kept_above = std::max(map.kept_above, kept.top().first);
      while (!kept.empty() && !(kept.top().first > map.kept_above)) {
        const std::int32_t tile = kept.top().second;
        kept.pop();
        free_slots.push_back(map.tile_slot[tile]);
        map.tile_slot[tile] = -1;
      }
    }
  }
};

SourceMapBuilder::SourceMapBuilder(const Layout& layout, const std::array<double, 3>& weights, bool chroma,
                                   std::size_t budget_pixels)
    : s_(std::make_unique<State>(layout, weights, chroma)) {
  State& s = *s_;
  s.dense = layout.kind() != LayoutKind::kLatLong;
  if (s.dense) return;
  LuminanceMap& m = s.map;
  m.width = layout.width();
  m.height = layout.height();
  m.sparse = true;
  m.up_units = m.down_units = 0.0;
  m.seg_sum_l.assign(kSegments, 0.0);
  m.seg_sum_omega.assign(kSegments, 0.0);
  m.tiles_x = (m.width + T - 1) / T;
  s.tiles_y = (m.height + T - 1) / T;
  m.tile_slot.assign(static_cast<std::size_t>(m.tiles_x) * s.tiles_y, -1);
  s.tile_max.assign(m.tile_slot.size(), -INFINITY);
  s.max_slots = std::max<std::size_t>(1, budget_pixels / (T * T));
  // Why reserve: grown by doubling, the slots' storage would peak at three times the budget
  // while it moves. At most the budget plus one tile row is held at once.
  const std::size_t most = std::min(m.tile_slot.size(), s.max_slots + m.tiles_x);
  m.tile_y.reserve(most * T * T);
  if (chroma) m.tile_chroma.reserve(most * 2 * T * T);
  for (int b = 0; b < 2; ++b) {
    const std::size_t n = static_cast<std::size_t>(T) * m.width;
    s.band_y[b].assign(n, 0.0f);
    if (chroma) {
      s.band_l[b].assign(n, 0.0);
      s.band_r[b].assign(n, 0.0f);
      s.band_b[b].assign(n, 0.0f);
    }
  }
  // The same segments as luminance_rows (extract_map.cpp, fill_rows).
  m.column_sector.resize(m.width);
  for (int i = 0; i < m.width; ++i) m.column_sector[i] = static_cast<std::uint8_t>(kSectors * (i + 0.5) / m.width);
  for (int k = 0, i = 0; k <= kSectors; ++k) {
    while (i < m.width && m.column_sector[i] < k) ++i;
    s.sector_start[k] = k == kSectors ? m.width : i;
  }
  m.row_segment.resize(m.height);
  for (int j = 0; j < m.height; ++j) {
    double omega = 0.0, up = 0.0, down = 0.0;
    layout.uniform_row_weights(j, &omega, &up, &down);
    const double el = 90.0 - 180.0 * (j + 0.5) / m.height;
    m.row_segment[j] = omega > 0.0 ? static_cast<std::uint8_t>(segment_index(-180.0, el)) : kMasked;
  }
  // segment_coefficients' sample (extract_map.cpp): every stride-th row and column.
  m.sample_stride = std::max(1, m.width / 2048);
  m.sample_width = (m.width + m.sample_stride - 1) / m.sample_stride;
  m.sample_y.assign(static_cast<std::size_t>(m.sample_width) * ((m.height + m.sample_stride - 1) / m.sample_stride), 0.0f);
}

SourceMapBuilder::~SourceMapBuilder() = default;

void SourceMapBuilder::add_rows(int y0, int n, const float* r, const float* g, const float* b) {
  State& s = *s_;
  if (s.dense) {
    luminance_rows(s.layout, s.w, y0, n, r, g, b, &s.map, s.chroma);
    return;
  }
  LuminanceMap& m = s.map;
  const int width = m.width;
  const std::array<double, 3>& w = s.w;
  // The sums as fill_rows makes them (per strip, then added), so that they are the same bits.
  double up = 0.0, down = 0.0;
  std::array<double, kSegments> sum_l{}, sum_omega{};
  for (int j = y0; j < y0 + n; ++j) {
    const std::size_t off = static_cast<std::size_t>(j - y0) * width;
    const int ty = j / T;
    const std::size_t band_off = static_cast<std::size_t>(j % T) * width;
    float* by = s.band_y[ty % 2].data() + band_off;
    double* bl = s.chroma ? s.band_l[ty % 2].data() + band_off : nullptr;
    if (s.chroma) {
      std::copy(r + off, r + off + width, s.band_r[ty % 2].data() + band_off);
      std::copy(b + off, b + off + width, s.band_b[ty % 2].data() + band_off);
    }
    float* tmax = s.tile_max.data() + static_cast<std::size_t>(ty) * m.tiles_x;
    float* sample = j % m.sample_stride == 0
                        ? m.sample_y.data() + static_cast<std::size_t>(j / m.sample_stride) * m.sample_width
                        : nullptr;
    // Lat-long: one set of weights for the whole row (Layout::uniform_row_weights).
    double omega = 0.0, upw = 0.0, downw = 0.0;
    s.layout.uniform_row_weights(j, &omega, &upw, &downw);
    const int band = m.row_segment[j];
    double row_up = 0.0, row_down = 0.0;
    // Why runs of one sector and a register for the current tile's maximum: the sums and the
    // maxima then stay in registers instead of a store and reload per pixel; each takes the
    // same values in the same order, so the bits are fill_rows'.
    int tile = 0;
    float tile_max = tmax[0];
    for (int k = 0; k < kSectors; ++k) {
      const int i0 = s.sector_start[k], i1 = s.sector_start[k + 1];
      const bool summed = omega > 0.0 && band != kMasked;
      const int sg = summed ? band + k : 0;
      double seg_l = sum_l[sg], seg_omega = sum_omega[sg];
      for (int i = i0; i < i1; ++i) {
        float yv = 0.0f;
        // luminance_rows codes every pixel's chroma, masked or not, from this l.
        const double l = w[0] * r[off + i] + w[1] * g[off + i] + w[2] * b[off + i];
        if (bl) bl[i] = l;
        if (omega > 0.0) {
          yv = static_cast<float>(l);
          row_up += l * upw;
          row_down += l * downw;
          if (summed) {
            seg_l += std::max(0.0, l) * omega;
            seg_omega += omega;
          }
        }
        by[i] = yv;
        if (i / T != tile) {
          tmax[tile] = tile_max;
          tile = i / T;
          tile_max = tmax[tile];
        }
        tile_max = std::max(tile_max, yv);
      }
      if (summed) {
        sum_l[sg] = seg_l;
        sum_omega[sg] = seg_omega;
      }
    }
    tmax[tile] = tile_max;
    if (sample)
      for (int k = 0; k < m.sample_width; ++k) sample[k] = by[static_cast<std::size_t>(k) * m.sample_stride];
    up += row_up;
    down += row_down;
    if (j % T == T - 1 || j == m.height - 1) {
      if (ty >= 1) s.decide(ty - 1);
      if (j == m.height - 1) s.decide(ty);
    }
  }
  m.up_units += up;
  m.down_units += down;
  for (int sg = 0; sg < kSegments; ++sg) {
    m.seg_sum_l[sg] += sum_l[sg];
    m.seg_sum_omega[sg] += sum_omega[sg];
  }
}

LuminanceMap SourceMapBuilder::finish() { return std::move(s_->map); }

bool map_covers_search(const LuminanceMap& map, const std::vector<Segment>& segments, const DefectReport& defects,
                       const ExtractOptions& o) {
  if (!map.sparse || map.kept_above == -INFINITY) return true;
  const float level = map.kept_above;  // every pixel of a tile not kept is at most this
  const SearchLevels levels = search_levels(segments, defects, o);
  // A peak could lie in a tile not kept: the peaks themselves are unknown.
  for (int s = 0; s < kSegments; ++s)
    if (levels.is_peak(s, level)) return false;
  // Every peak is in a kept tile. The regions are whole when no segment holding a peak has
  // its floor below the level (a segment without a peak has no region, whatever its floor).
  bool whole = true;
  map.for_each_kept_pixel(
      [&](std::int64_t, int s, float y) {
        if (levels.is_peak(s, y) && level > levels.region_floor(s, y >= levels.plateau)) whole = false;
      },
      levels.lowest_peak());
  return whole;
}

}  // namespace probe
