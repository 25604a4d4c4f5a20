// Bright-source extraction (Valiev et al. §2; docs/formulas.md §10): find the sun and other small
// bright sources of a probe, cut them down to the surrounding sky and replace them by directional
// lights that carry exactly what was removed.
//
// The three coefficients, from each 45° × 45° segment of the sphere (8 azimuth sectors × 2
// elevation bands per hemisphere). The paper derives them from the segment's mean luminance by
// an empirical formula it does not give; ours uses two statistics of the segment:
//   B = the segment's sky level, its solid-angle-weighted median luminance. Why not the mean M:
//       a sun of 80 klx inside a 0.5 sr segment raises M by 160 klx/sr, 20× a clear sky, so
//       thresholds scaled by M would miss every under-exposed sun; the median ignores the
//       source (it covers far less than half of the segment) and still follows the sky.
//   M = the segment's mean luminance, which includes the source.
//   (1) peak threshold  T_peak = peak_factor · B           (default 20)
//       A clear CIE sky is brightest just around the sun, at ~11× (types 11–12) to ~17× (type
//       15) the zenith, and rarely more than ~8× its segment's median; 20 keeps that circumsolar
//       glow, bright clouds and noise out, while real suns stand 10³–10⁵ above the sky even
//       when clipped or under-exposed (measured on real outdoor probes, man page).
//   (3) source minimum  T_min  = min_factor · B            (default 4)
//       Low enough to take a clipped sun's bloom and a disc's anti-aliased rim (a pixel 1 %
//       covered by a 1.6·10⁹ cd/m² disc is still 10³ above the sky), high enough that the
//       circumsolar sky taken with it is only a few degrees wide (≤ 0.2 % of the sun's energy
//       on a CIE 12 sky).
//   (2) maximum radius  R = clamp(R0 · (1 + log10(M / B)), R0, Rmax), R0 = 1.5°, Rmax = 6°,
//       and at least two pixels. A segment whose mean stands far above its median holds a
//       stronger source, whose lens glare spreads wider; a source's region stops at T_min in
//       any case, so R only separates neighbouring sources (lamps, leaves) and bounds the cut.
// Each can be overridden: as a factor of B, or in absolute cd/m² (radius in degrees).
//
// A source: the brightest pixel not yet taken that exceeds its segment's T_peak is a peak; its
// source is every pixel connected to it (through the layout's neighbours, across seams and cube
// edges) that is brighter than T_min of the peak's segment and lies within R of the peak.
// Brighter pixels beyond R start other sources; a source that straddles segments is found
// once. Sources stay in the upper hemisphere unless the lower one is requested.
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/range.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// Which found sources become lights (classify_sources).
enum class SourcePolicy {
  kCompact,  // the sun, and lamp-sized sources (spread ≤ 1° or two pixels, not part of a larger
             // bright area) that give ≥ min_share of the cut sky's horizontal illuminance; the
             // rest (windows, clouds, glare, specks) stay in the map
  kAll,      // every source found (the paper's method), up to max_lights
};

struct ExtractOptions {
  double peak_factor = 20.0;
  double min_factor = 4.0;
  std::optional<double> peak_nits;   // absolute T_peak (cd/m²), overrides peak_factor
  std::optional<double> min_nits;    // absolute T_min (cd/m²), overrides min_factor
  std::optional<double> radius_deg;  // fixed R, overrides the formula
  double radius_base_deg = 1.5;      // R0
  double radius_max_deg = 6.0;       // Rmax
  int max_lights = 16;               // the strongest N become lights; the rest stay in the map
  double min_illuminance_lux = 0.0;  // weaker sources stay in the map
  SourcePolicy sources = SourcePolicy::kCompact;
  // kCompact: a source other than the sun becomes a light when its normal illuminance is at least
  // this fraction of the map's horizontal illuminance (before the cut).
  double min_share = 0.02;
  bool lower_hemisphere = false;     // also look for sources below the horizon
  double nits_per_unit = 179.0;
  int threads = 0;
};

// One 45° × 45° segment and the coefficients derived from it (cd/m², degrees).
struct Segment {
  double azimuth_min_deg = 0, azimuth_max_deg = 0;      // map azimuth
  double elevation_min_deg = 0, elevation_max_deg = 0;
  double solid_angle_sr = 0;
  double mean_nits = 0;     // M
  double level_nits = 0;    // B (median)
  double peak_threshold_nits = 0;
  double min_nits = 0;
  double radius_deg = 0;
  bool searched = false;    // lower-hemisphere segments only with lower_hemisphere
};

// Luminance of every pixel (pixel units; 0 for masked pixels), and the segment statistics.
struct LuminanceMap {
  int width = 0, height = 0;
  std::vector<float, DefaultInitAllocator<float>> y;  // row-major
  std::vector<std::uint8_t, DefaultInitAllocator<std::uint8_t>> seg;  // segment, 255: masked pixel
  double up_units = 0;           // ∫ Y max(0, d_y) dΩ: horizontal illuminance / K
  double down_units = 0;         // ∫ Y max(0, −d_y) dΩ
  // Without the image (probe-range streams it): each pixel's R/Y and B/Y as 8-bit codes,
  // 128 + 32·log2(ratio) (2 % steps over 1/16 … 16), so that sources still have a colour.
  // Filled by luminance_rows when chroma is requested; empty otherwise.
  std::vector<std::uint8_t, DefaultInitAllocator<std::uint8_t>> chroma;  // 2 per pixel
  // Per segment: ∫ Y dΩ and ∫ dΩ over every pixel (the segment's mean).
  std::vector<double> seg_sum_l, seg_sum_omega;

  // Sparse maps (SourceMapBuilder; lat-long only): y, seg and chroma stay empty, and only the
  // tiles of kTile² pixels near a bright pixel hold their luminance and chroma codes.
  static constexpr int kTile = 16;
  bool sparse = false;
  int tiles_x = 0;
  std::vector<std::int32_t> tile_slot;      // per tile (row-major): its slot, −1 when not kept
  std::vector<float> tile_y;                // kTile² per slot, row-major within the tile
  std::vector<std::uint8_t> tile_chroma;    // 2·kTile² per slot
  std::vector<float> slot_peak;             // per slot: the largest luminance of its tile
  // Every pixel of a tile not kept has a luminance at most `kept_above` (−∞: every tile kept).
  float kept_above = -INFINITY;
  std::vector<std::uint8_t> row_segment;    // lat-long: the segment band of each row (kMasked)
  std::vector<std::uint8_t> column_sector;  // and the azimuth sector of each column
  // segment_coefficients' sample: every sample_stride-th row and column, row-major.
  int sample_stride = 1, sample_width = 0;
  std::vector<float> sample_y;

  float at(int i, int j) const { return lum(static_cast<std::int64_t>(j) * width + i); }
  // Pixel p = j · width + i: its luminance (−∞ in a tile a sparse map did not keep), segment,
  // and chroma codes (nullptr without them).
  float lum(std::int64_t p) const {
    if (!sparse) return y[p];
    const std::int32_t slot = tile_slot[tile_of(p)];
    return slot < 0 ? -INFINITY : tile_y[static_cast<std::size_t>(slot) * kTile * kTile + in_tile(p)];
  }
  int segment(std::int64_t p) const {
    if (!sparse) return seg[p];
    const int s = row_segment[p / width];
    return s == 255 ? 255 : s + column_sector[p % width];
  }
  bool has_chroma() const { return sparse ? !tile_chroma.empty() : !chroma.empty(); }
  const std::uint8_t* chroma_of(std::int64_t p) const {
    if (!sparse) return chroma.data() + 2 * p;
    const std::int32_t slot = tile_slot[tile_of(p)];
    return tile_chroma.data() + 2 * (static_cast<std::size_t>(slot) * kTile * kTile + in_tile(p));
  }
  std::size_t tile_of(std::int64_t p) const {
    return static_cast<std::size_t>((p / width) / kTile) * tiles_x + static_cast<std::size_t>((p % width) / kTile);
  }
  static std::size_t in_tile_of(int i, int j) { return static_cast<std::size_t>(j % kTile) * kTile + i % kTile; }
  std::size_t in_tile(std::int64_t p) const { return in_tile_of(static_cast<int>(p % width), static_cast<int>(p / width)); }
  // Calls fn(p, segment, luminance) for every unmasked pixel p of the kept tiles of a sparse
  // map, tile by tile (row-major within each), but for the tiles whose every pixel is below
  // at_least (the searches for peaks skip most tiles so).
  template <class Fn>
  void for_each_kept_pixel(Fn&& fn, float at_least = -INFINITY) const {
    // segment(p) and lum(p) by the tile's own rows (this visits every kept pixel: all of a 2k map's).
    for (std::size_t t = 0; t < tile_slot.size(); ++t) {
      if (tile_slot[t] < 0 || slot_peak[static_cast<std::size_t>(tile_slot[t])] < at_least) continue;
      const int i0 = static_cast<int>(t % tiles_x) * kTile, j0 = static_cast<int>(t / tiles_x) * kTile;
      const float* tile = tile_y.data() + static_cast<std::size_t>(tile_slot[t]) * kTile * kTile;
      for (int j = j0; j < std::min(height, j0 + kTile); ++j) {
        const int band = row_segment[j];
        if (band == 255) continue;
        const float* row = tile + static_cast<std::size_t>(j - j0) * kTile;
        for (int i = i0; i < std::min(width, i0 + kTile); ++i)
          fn(static_cast<std::int64_t>(j) * width + i, band + column_sector[i], row[i - i0]);
      }
    }
  }
};

// Builds the map the source search needs while a probe streams (probe-range), without the
// full-resolution luminance map on lat-long probes: during the stream it keeps each 16² tile's
// largest luminance and, of the tiles near a bright one (those whose own or a neighbour tile's
// largest luminance, across the seam and the poles, is above a level that rises to hold at most
// `budget_pixels`), the luminance and chroma codes; plus the segments' integrals and the
// sample segment_coefficients reads. Why that is enough: the search only looks at pixels above
// its segments' T_min, and at rings of up to 6 pixels around them, so when the level stays at or
// below every T_min (covers()) the sparse map gives exactly the dense map's results. Other
// layouts get the dense map (luminance_rows).
class SourceMapBuilder {
 public:
  SourceMapBuilder(const Layout& layout, const std::array<double, 3>& weights, bool chroma,
                   std::size_t budget_pixels = std::size_t{1} << 23);
  ~SourceMapBuilder();
  // Rows y0 … y0+n−1, in order.
  void add_rows(int y0, int n, const float* r, const float* g, const float* b);
  // The map, once every row was added.
  LuminanceMap finish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// Whether a map holds every pixel the search (find_sources, cut_sources) reads for these
// segments and defects: always for a dense map; for a sparse one when every tile it dropped
// lies at or below the search's smallest region floor.
bool map_covers_search(const LuminanceMap& map, const std::vector<Segment>& segments,
                       const DefectReport& defects, const ExtractOptions& options);

// Fills map (resized) from a planar RGB image. Parallel over rows.
void luminance_map(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                   int threads, LuminanceMap* map);
// The same, row by row, for callers that stream (probe-range): rows y0 … y0+n−1.
void luminance_rows(const Layout& layout, const std::array<double, 3>& weights, int y0, int n,
                    const float* r, const float* g, const float* b, LuminanceMap* map,
                    bool chroma = false);

// The 32 segments (16 upper, then 16 lower) with their coefficients, in cd/m².
std::vector<Segment> segment_coefficients(const LuminanceMap& map, const Layout& layout,
                                          const ExtractOptions& options);

// A found source before it is cut: its pixels, in the order they were reached.
struct SourceRegion {
  int peak_x = 0, peak_y = 0;
  int segment = 0;
  bool plateau = false;              // seeded by a clipping plateau (plateau_level_units)
  std::vector<std::int64_t> pixels;  // j · width + i
};

// The luminance (pixel units) from which a pixel belongs to the clipping plateau: a neutral pixel
// within one half-float step of the largest channel value, when the defects hold a plateau
// (DefectReport::plateau) or values at the half-float ceiling; +∞ otherwise.
float plateau_level_units(const DefectReport& defects);

// The sources in decreasing peak luminance (at most 4096; see the .cpp for why a cap). Peaks are
// the pixels above their segment's T_peak and, above the horizon, the clipping plateau's pixels
// (a clipped sun may stand only 1.5–3× above the circumsolar sky).
std::vector<SourceRegion> find_sources(const LuminanceMap& map, const Layout& layout,
                                       const std::vector<Segment>& segments, const DefectReport& defects,
                                       const ExtractOptions& options);

// What cutting one source removes. Filled pixel values replace the source's pixels (per
// channel: a smooth inverse-distance fill from the ring of pixels around the source, never
// above the original, so the removed part is ≥ 0 and energy is conserved exactly).
struct CutSource {
  Light light;                    // kind and reason filled in by classify_sources
  std::array<double, 3> removed_rgb_sr{};  // Σ ΔRGB·Ω (pixel units × sr)
  double removed_y_sr = 0;        // Σ ΔY·Ω (pixel units × sr)
  double removed_up_sr = 0;       // Σ ΔY·∫max(0, d_y)dΩ: what the cut takes from the horizontal
  double spread_deg = 0;          // energy-weighted RMS angle from the centroid
  double contrast = 0;            // peak luminance / segment level B
  int region = 0;                 // index among the regions found
  std::vector<int> borders;       // regions it borders (a bright area split by the radius)
  std::array<double, 3> colour{}; // removed RGB normalised to luminance 1
  int segment = 0;
  double segment_level_nits = 0;
  double fill_nits = 0;           // mean luminance of the fill
  std::vector<std::int64_t> pixels;
  std::vector<std::array<float, 3>> filled;  // replacement values, one per pixel
};

// Measures (and prepares the fill of) each region. channels: 1 (luminance map only; the fill
// is then of luminance) or 3 (img given). defects: probe-range's clipping detection, for
// `saturated`. taken: pixels of every region found (rings avoid them).
std::vector<CutSource> cut_sources(const LuminanceMap& map, const Image* img, const Layout& layout,
                                   const std::array<double, 3>& weights,
                                   const std::vector<SourceRegion>& regions,
                                   const std::vector<Segment>& segments, const DefectReport& defects,
                                   const ExtractOptions& options);

// Kinds: at most one "sun", the rest "bright-source"; each light's extra["kind_reason"] says
// why. The sun is the strongest source above the horizon that is compact (spread ≤ 3°, not
// bordering a source of ≥ 1/3 its illuminance), and only if it is also neutral or warm (b/r, g/r
// ≤ 1.25), stands ≥ 100× above its segment's sky and gives ≥ 3 % of the cut sky's horizontal
// illuminance at normal incidence (both waived when it is saturated), and ≥ 3× the next source.
// Then drops (they stay in the map) sources below min_illuminance_lux, under SourcePolicy::kCompact
// every source but the sun that is extended or below min_share, and all beyond max_lights.
// sky_horizontal_lux: of the map with every source found cut; total_horizontal_lux: of the map
// as given (min_share's reference, which no cut changes).
void classify_sources(std::vector<CutSource>* sources, double sky_horizontal_lux, double total_horizontal_lux,
                      const ExtractOptions& options);

// Writes the fill into img (channels 3) — the cut map.
void apply_cut(const std::vector<CutSource>& sources, Image* img);

struct ExtractResult {
  std::vector<Segment> segments;
  std::vector<CutSource> sources;   // kept, strongest first
  int regions_found = 0;            // before max_lights / min_illuminance
  double sky_horizontal_lux_before = 0;  // upper hemisphere of the map as given
  double sky_horizontal_lux_after = 0;   // of the cut map
  double lights_horizontal_lux = 0;
  // sun : sky horizontal illuminance (the paper's 1:1, 1:5), 0 without a sun
  double sun_sky_ratio = 0;
  // analyse_sources on a sparse map that does not cover the search (map_covers_search): nothing
  // else is filled in; the caller needs a dense map.
  bool map_incomplete = false;
};

// The whole job on an image in memory: img becomes the cut map when cut is true. map: its
// luminance map if the caller made it already (while reading, luminance_rows), else computed.
ExtractResult extract_sources(Image* img, const Layout& layout, const std::array<double, 3>& weights,
                              const DefectReport& defects, const ExtractOptions& options,
                              bool cut = true, const LuminanceMap* map = nullptr);
// The same on a luminance map alone (probe-range's sun : sky ratio): nothing is cut.
ExtractResult analyse_sources(const LuminanceMap& map, const Layout& layout,
                              const std::array<double, 3>& weights, const DefectReport& defects,
                              const ExtractOptions& options);

}  // namespace probe
