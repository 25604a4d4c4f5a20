// Extraction, stage 1: the luminance map and the segments' coefficients (extract.h).
#include "probe/sun/extract.h"

#include "probe/photometry/log_histogram.h"

#include "sun/extract_internal.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>

namespace probe {

using namespace extract_detail;

namespace extract_detail {

int segment_index(double azimuth_deg, double elevation_deg) {
  const int sector = std::clamp(static_cast<int>(std::floor((azimuth_deg + 180.0) / 45.0)), 0, kSectors - 1);
  int band;  // 0: [0, 45), 1: [45, 90] above; 2: [−45, 0), 3: [−90, −45) below
  if (elevation_deg >= 0.0) band = elevation_deg >= 45.0 ? 1 : 0;
  else band = elevation_deg >= -45.0 ? 2 : 3;
  return band * kSectors + sector;
}

int segment_of(const Vec3& d) {
  double az = 0.0, el = 0.0;
  azimuth_elevation_deg(d, &az, &el);
  return segment_index(az, el);
}

double chroma_ratio(std::uint8_t code) { return code == 0 ? 0.0 : std::exp2((code - 128.0) / 32.0); }

}  // namespace extract_detail

namespace {

void resize_map(const Layout& layout, LuminanceMap* map) {
  const std::size_t n = static_cast<std::size_t>(layout.width()) * layout.height();
  if (map->width != layout.width() || map->height != layout.height() || map->y.size() != n) {
    map->width = layout.width();
    map->height = layout.height();
    // Why resize without a value: every pixel is written by fill_rows; zeroing 640 MB (16k)
    // first would cost a pass.
    map->y.resize(n);
    map->seg.resize(n);
    map->up_units = map->down_units = 0.0;
    map->seg_sum_l.assign(kSegments, 0.0);
    map->seg_sum_omega.assign(kSegments, 0.0);
  }
}

// What a pass over some rows adds to the map's integrals. Kept per strip and added in row
// order, so that results do not depend on how threads took the strips.
struct Sums {
  double up = 0.0, down = 0.0;
  std::array<double, kSegments> sum_l{}, sum_omega{};
  void add_to(LuminanceMap* map) const {
    map->up_units += up;
    map->down_units += down;
    for (int s = 0; s < kSegments; ++s) {
      map->seg_sum_l[s] += sum_l[s];
      map->seg_sum_omega[s] += sum_omega[s];
    }
  }
};

// Rows j0 … j1−1 of the map from channel rows starting at row j0.
void fill_rows(const Layout& layout, const std::array<double, 3>& w, int j0, int j1, const float* r,
               const float* g, const float* b, LuminanceMap* map, Sums* sums) {
  const int width = layout.width();
  std::vector<double> omega(width), upw(width), downw(width);
  std::vector<std::uint8_t> latlong_sector;
  const bool latlong = layout.kind() == LayoutKind::kLatLong;
  if (latlong) {
    latlong_sector.resize(width);
    for (int i = 0; i < width; ++i) latlong_sector[i] = static_cast<std::uint8_t>(kSectors * (i + 0.5) / width);
  }
  for (int j = j0; j < j1; ++j) {
    const std::size_t off = static_cast<std::size_t>(j - j0) * width;
    float* y = map->y.data() + static_cast<std::size_t>(j) * width;
    std::uint8_t* seg = map->seg.data() + static_cast<std::size_t>(j) * width;
    layout.row_weights(j, omega.data(), upw.data(), downw.data());
    double row_up = 0.0, row_down = 0.0;
    int band_base = 0;
    if (latlong) {
      const double el = 90.0 - 180.0 * (j + 0.5) / layout.height();
      band_base = segment_index(-180.0, el);
    }
    for (int i = 0; i < width; ++i) {
      if (!(omega[i] > 0.0)) {
        y[i] = 0.0f;
        seg[i] = kMasked;
        continue;
      }
      const double l = w[0] * r[off + i] + w[1] * g[off + i] + w[2] * b[off + i];
      y[i] = static_cast<float>(l);
      row_up += l * upw[i];
      row_down += l * downw[i];
      int s;
      if (latlong) {
        s = band_base + latlong_sector[i];
      } else {
        Vec3 d;
        s = layout.pixel_direction(i, j, &d) ? segment_of(d) : kMasked;
      }
      seg[i] = static_cast<std::uint8_t>(s);
      if (s == kMasked) continue;
      const double lp = std::max(0.0, l);
      sums->sum_l[s] += lp * omega[i];
      sums->sum_omega[s] += omega[i];
    }
    sums->up += row_up;
    sums->down += row_down;
  }
}

}  // namespace

void luminance_map(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                   int threads, LuminanceMap* map) {
  map->width = 0;  // force a fresh map
  resize_map(layout, map);
  constexpr int kRows = 64;  // rows a strip of the sums: fixed, so the sums do not depend on threads
  std::vector<Sums> strips((layout.height() + kRows - 1) / kRows);
  const std::size_t w = static_cast<std::size_t>(img.width());
  parallel_for(static_cast<int>(strips.size()), 1, threads, [&](int s0, int s1) {
    for (int s = s0; s < s1; ++s) {
      const int j0 = s * kRows, j1 = std::min(layout.height(), j0 + kRows);
      const std::size_t off = static_cast<std::size_t>(j0) * w;
      fill_rows(layout, weights, j0, j1, img.plane(0) + off, img.plane(1) + off, img.plane(2) + off, map,
                &strips[s]);
    }
  });
  for (const auto& s : strips) s.add_to(map);
}

void luminance_rows(const Layout& layout, const std::array<double, 3>& weights, int y0, int n,
                    const float* r, const float* g, const float* b, LuminanceMap* map, bool chroma) {
  resize_map(layout, map);
  if (chroma) {
    const std::size_t w = static_cast<std::size_t>(layout.width());
    if (map->chroma.size() != 2 * map->y.size()) map->chroma.resize(2 * map->y.size());
    for (std::size_t k = 0; k < static_cast<std::size_t>(n) * w; ++k) {
      const double l = weights[0] * r[k] + weights[1] * g[k] + weights[2] * b[k];
      std::uint8_t* code = map->chroma.data() + 2 * (static_cast<std::size_t>(y0) * w + k);
      code[0] = chroma_code(r[k], l);
      code[1] = chroma_code(b[k], l);
    }
  }
  Sums sums;
  fill_rows(layout, weights, y0, y0 + n, r, g, b, map, &sums);
  sums.add_to(map);
}

std::vector<Segment> segment_coefficients(const LuminanceMap& map, const Layout& layout,
                                          const ExtractOptions& o) {
  // The segments' medians from a histogram of every stride-th row and column. Why 2048: the
  // stride keeps ~2·10⁶ samples (every pixel up to 2k wide), far more than the median of 32
  // segments needs, and makes the histogram's cost on a 16k map vanish. Serial, so exact and
  // deterministic.
  const int stride = std::max(1, map.width / 2048);
  std::vector<LogHistogram> hist(kSegments);
  std::vector<double> omega(map.width);
  for (int j = 0; j < map.height; j += stride) {
    double uniform = 0.0, up = 0.0, down = 0.0;
    const bool same = layout.uniform_row_weights(j, &uniform, &up, &down);
    if (!same) layout.row_weights(j, omega.data(), nullptr, nullptr);
    const std::size_t off = static_cast<std::size_t>(j) * map.width;
    if (map.sparse) {
      // Lat-long: the row's segment band and the columns' sectors, the sample's own row.
      const int band = map.row_segment[j];
      if (band == kMasked) continue;
      const float* sample = map.sample_y.data() + static_cast<std::size_t>(j / stride) * map.sample_width;
      for (int k = 0; k < map.sample_width; ++k)
        hist[band + map.column_sector[k * stride]].add(std::max(0.0f, sample[k]), uniform);
      continue;
    }
    for (int i = 0; i < map.width; i += stride) {
      const int s = map.seg[off + i];
      if (s != kMasked) hist[s].add(std::max(0.0f, map.y[off + i]), same ? uniform : omega[i]);
    }
  }
  const double k = o.nits_per_unit;
  // Why two pixels: a source must be able to hold its anti-aliased rim even when R is smaller
  // than the pixels (a 1k map's pixel is 0.35°).
  const double pixel_deg = std::sqrt(4.0 * kPi / (static_cast<double>(map.width) * map.height)) / kDeg;
  std::vector<Segment> out(kSegments);
  for (int s = 0; s < kSegments; ++s) {
    Segment& g = out[s];
    const int band = s / kSectors, sector = s % kSectors;
    g.azimuth_min_deg = -180.0 + 45.0 * sector;
    g.azimuth_max_deg = g.azimuth_min_deg + 45.0;
    const double lo[] = {0.0, 45.0, -45.0, -90.0};
    g.elevation_min_deg = lo[band];
    g.elevation_max_deg = lo[band] + 45.0;
    g.searched = band < 2 || o.lower_hemisphere;
    g.solid_angle_sr = map.seg_sum_omega[s];
    if (g.solid_angle_sr <= 0.0) continue;
    g.mean_nits = map.seg_sum_l[s] / g.solid_angle_sr * k;
    g.level_nits = hist[s].percentile(50.0, hist[s].total_weight()) * k;
    // Why the 1 cd/m² floor: a black segment (an unlit room, a masked ground) has B = 0, and any
    // noise in it would be a source; the paper treats luminance below 1 cd/m² as sensor noise
    // (Valiev et al. §3; docs/conventions.md, Units), so thresholds never fall below the factors
    // times that.
    const double level = std::max(g.level_nits, 1.0);
    g.peak_threshold_nits = o.peak_nits ? *o.peak_nits : o.peak_factor * level;
    g.min_nits = o.min_nits ? *o.min_nits : o.min_factor * level;
    // A source minimum above the peak threshold (--min-nits with --peak-factor) would make a
    // peak's own rim pixels peaks of their own: the minimum never exceeds the threshold.
    g.min_nits = std::min(g.min_nits, g.peak_threshold_nits);
    if (o.radius_deg) {
      g.radius_deg = *o.radius_deg;
    } else {
      const double contrast = std::max(1.0, g.mean_nits / level);
      g.radius_deg = std::clamp(o.radius_base_deg * (1.0 + std::log10(contrast)), o.radius_base_deg,
                                o.radius_max_deg);
    }
    g.radius_deg = std::max(g.radius_deg, 2.0 * pixel_deg);
  }
  return out;
}

}  // namespace probe
