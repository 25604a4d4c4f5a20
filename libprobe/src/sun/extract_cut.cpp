// Extraction, stage 3: the fill, the lights, their kinds, and the whole job (extract.h).
#include "probe/sun/extract.h"
#include "probe/sky/daylight.h"
#include "probe/core/number_format.h"

#include "sun/extract_internal.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace probe {

using namespace extract_detail;

namespace {

// Why 256: the fill of a pixel is an inverse-distance mean over the ring, so its cost is
// pixels × samples; 256 evenly spaced samples of a ring describe a smooth sky around a source of
// any size, and keep a 6° source of a 16k map (2·10⁵ pixels) under a tenth of a second.
constexpr std::size_t kRingSamples = 256;
// Ring layers: two pixels of sky around the source, more when those are too few (a source
// squeezed between others).
constexpr int kRingLayers = 2, kRingLayersMax = 6;
constexpr std::size_t kRingMinPixels = 8;
// Shrinking a region to what stands out of its ring (cut_sources).
constexpr double kShrink = 1.5;
constexpr int kShrinkPasses = 3;

// The sun's classification limits (extract.h, man page).
// Measured on real outdoor probes (man page): real suns, clipped or not, have spreads 0.2–0.8°,
// contrasts 10³–10⁵, prominences 0.07–8 and dominances ≥ 50; the refused specks, afterglows and
// stage lamps have contrast 38, prominence 0.0006–0.019 or dominance 2.2. A saturated source is
// exempt from the contrast and prominence tests: what the camera kept of it says nothing of its
// true luminance (a sun clipped at 30× its sky is still the sun, and the one to compensate).
constexpr double kSunSpreadMaxDeg = 3.0;   // energy-weighted RMS radius: the disc 0.27°, bloom
constexpr double kSunBlueMax = 1.25;       // b/r and g/r of the removed light: neutral or warm
constexpr double kSunContrastMin = 100.0;  // peak / segment sky level: a camera sees the sun ≥ 100× its sky
constexpr double kSunProminenceMin = 0.03; // normal illuminance / cut sky's horizontal illuminance
constexpr double kSunDominance = 3.0;      // × the next source's illuminance
// SourcePolicy::kCompact: the widest source other than the sun that becomes a light. Why 1°
// (or two pixels of a coarse map): lamps and the sun measure 0.3–0.8° on the shared probes' 1k
// maps, the windows of a hall and a stage's softboxes 0.9–1.8°; a light's penumbra and its
// cosine error grow with the source's size, and map sampling renders a window as well.
constexpr double kLightSpreadMaxDeg = 1.0;

// A sun that gives at least this fraction of the clear sky's direct normal illuminance at its
// elevation was captured, whatever its flat top says (a disc rendered or calibrated uniform). Why
// one half: probe-compensate calls a sun under-estimated below half its model's ratio, so a sun
// above half the clear-sky sun is one nothing would raise; a camera's clip keeps a few per cent.
constexpr double kCapturedSunFraction = 0.5;

// Whether a source holding the file's largest channel value is clipped, and why (extract.h).
bool clipped_in_capture(const Light& l, const DefectReport& d, std::string* why) {
  if (d.at_half_ceiling > 0) {
    *why = "at the half-float ceiling 65504 (clipped in storage)";
    return true;
  }
  const std::string plateau = d.plateau ? std::to_string(d.near_max_pixels) + " neutral pixels at the file's maximum " +
                                              format_sig(d.max_channel)
                                        : "a neutral peak at the file's maximum " + format_sig(d.max_channel);
  if (l.elevation_deg > 0.0) {
    DaylightOptions day;
    day.air_mass = AirMassModel::kKastenYoung1989;
    const double clear = ies_direct_normal_lux(IesSky::kClear, std::min(l.elevation_deg, 90.0) * kDeg, day);
    if (l.illuminance_lux >= kCapturedSunFraction * clear) {
      *why = plateau + ", but " + format_sig(l.illuminance_lux) + " lx is at least " +
             format_fixed(kCapturedSunFraction, 1) + " × the clear-sky sun's " + format_sig(clear) + " lx at " +
             format_fixed(l.elevation_deg, 1) + "°: captured, not clipped";
      return false;
    }
  }
  *why = plateau + " (clipped in the capture)";
  return true;
}

struct RingSample {
  Vec3 d;
  std::array<float, 3> v;
};

}  // namespace

std::vector<CutSource> cut_sources(const LuminanceMap& map, const Image* img, const Layout& layout,
                                   const std::array<double, 3>& w, const std::vector<SourceRegion>& regions,
                                   const std::vector<Segment>& segments, const DefectReport& defects,
                                   const ExtractOptions& o) {
  const double k = o.nits_per_unit;
  const int width = map.width;
  PixelSet all(static_cast<std::int64_t>(map.width) * map.height);
  std::unordered_map<std::int64_t, int> owner;
  for (std::size_t n = 0; n < regions.size(); ++n)
    for (auto p : regions[n].pixels) {
      all.insert(p);
      owner[p] = static_cast<int>(n);
    }
  const double pixel_rad = std::sqrt(4.0 * kPi / (static_cast<double>(map.width) * map.height));
  const double eps2 = 0.25 * pixel_rad * pixel_rad;
  const double clip_level = defects.max_channel - half_step(defects.max_channel);
  const float plateau = plateau_level_units(defects);
  auto value = [&](std::int64_t p) -> std::array<float, 3> {
    if (!img) {
      const float y = map.lum(p);
      return {y, y, y};
    }
    return {img->plane(0)[p], img->plane(1)[p], img->plane(2)[p]};
  };
  auto luminance = [&](const std::array<double, 3>& c) {
    return img ? w[0] * c[0] + w[1] * c[1] + w[2] * c[2] : c[0];
  };

  std::vector<CutSource> out;
  out.reserve(regions.size());
  std::vector<std::int64_t> around;
  // The ring of a region: layers of pixels around it that no source holds; also which regions
  // it borders.
  auto ring_of = [&](const std::vector<std::int64_t>& pixels, int index, std::set<int>* borders) {
    std::unordered_set<std::int64_t> ring_set;
    std::vector<std::int64_t> frontier = pixels, ring;
    for (int layer = 0; layer < kRingLayersMax; ++layer) {
      if (layer >= kRingLayers && ring.size() >= kRingMinPixels) break;
      std::vector<std::int64_t> next;
      for (auto q : frontier) {
        around.clear();
        sphere_neighbours(layout, static_cast<int>(q % width), static_cast<int>(q / width), &around);
        for (auto n : around) {
          if (all.contains(n)) {
            if (layer == 0 && owner.at(n) != index) borders->insert(owner.at(n));
            continue;
          }
          if (map.segment(n) == kMasked || !ring_set.insert(n).second) continue;
          next.push_back(n);
        }
      }
      ring.insert(ring.end(), next.begin(), next.end());
      frontier.swap(next);
      if (frontier.empty()) break;
    }
    std::vector<RingSample> samples;
    const std::size_t stride = std::max<std::size_t>(1, (ring.size() + kRingSamples - 1) / kRingSamples);
    for (std::size_t n = 0; n < ring.size(); n += stride) {
      RingSample rs;
      layout.pixel_direction(static_cast<int>(ring[n] % width), static_cast<int>(ring[n] / width), &rs.d);
      rs.v = value(ring[n]);
      samples.push_back(rs);
    }
    return samples;
  };
  // The smooth fill at direction d: inverse-distance mean of the ring (or `level` without one).
  auto fill_at = [&](const Vec3& d, const std::vector<RingSample>& samples, float level) {
    std::array<double, 3> fill{level, level, level};
    if (samples.empty()) return fill;
    std::array<double, 3> sum{0.0, 0.0, 0.0};
    double wsum = 0.0;
    for (const auto& rs : samples) {
      const double wt = 1.0 / ((d - rs.d).length2() + eps2);
      wsum += wt;
      for (int ch = 0; ch < 3; ++ch) sum[ch] += wt * rs.v[ch];
    }
    for (int ch = 0; ch < 3; ++ch) fill[ch] = sum[ch] / wsum;
    return fill;
  };

  for (std::size_t index = 0; index < regions.size(); ++index) {
    const SourceRegion& r = regions[index];
    const float level = static_cast<float>(segments[r.segment].level_nits / k);
    const std::int64_t peak = static_cast<std::int64_t>(r.peak_y) * width + r.peak_x;
    // Shrink the region to what stands out of the sky around it: a pixel whose luminance is
    // below kShrink × the fill from the ring is sky (the circumsolar glow of a low sun under
    // CIE types 14–15 lies above T_min for ~2° and would otherwise be taken with the sun), and
    // goes back to the map and to the ring. Why 1.5: a pixel of sky plus a sliver of the sun's
    // disk that stays in the map then holds at most half its sky's luminance of sun, a few
    // 10⁻³ of the sun's energy over the rim, while sky pixels exceed their neighbours' mean by
    // a few per cent at most.
    std::vector<std::int64_t> pixels = r.pixels;
    std::set<int> borders;
    std::vector<RingSample> samples;
    for (int pass = 0;; ++pass) {
      borders.clear();
      samples = ring_of(pixels, static_cast<int>(index), &borders);
      if (pass == kShrinkPasses) break;
      std::vector<std::int64_t> keep;
      keep.reserve(pixels.size());
      for (auto p : pixels) {
        Vec3 d;
        layout.pixel_direction(static_cast<int>(p % width), static_cast<int>(p / width), &d);
        const auto orig = value(p);
        const auto fill = fill_at(d, samples, level);
        const double lo = luminance({orig[0], orig[1], orig[2]}), lf = luminance(fill);
        if (p == peak || lo >= kShrink * lf || (r.plateau && map.lum(p) >= plateau)) keep.push_back(p);
      }
      if (keep.size() == pixels.size()) break;
      std::unordered_set<std::int64_t> kept(keep.begin(), keep.end());
      for (auto p : pixels)
        if (!kept.count(p)) {
          all.erase(p);
          owner.erase(p);
        }
      pixels.swap(keep);
    }

    CutSource c;
    c.region = static_cast<int>(index);
    c.borders.assign(borders.begin(), borders.end());
    c.segment = r.segment;
    c.segment_level_nits = segments[r.segment].level_nits;
    c.pixels = pixels;
    c.filled.resize(pixels.size());
    Vec3 v(0.0, 0.0, 0.0);
    double omega_sum = 0.0, fill_y_omega = 0.0, max_channel = 0.0;
    double red_sum = 0.0, blue_sum = 0.0;  // ΔY·Ω-weighted R/Y and B/Y (luminance-only maps)
    const bool chroma = !img && map.has_chroma();
    std::vector<Vec3> dirs(pixels.size());
    std::vector<double> dy_omega(pixels.size());
    for (std::size_t n = 0; n < pixels.size(); ++n) {
      const std::int64_t p = pixels[n];
      const int i = static_cast<int>(p % width), j = static_cast<int>(p / width);
      Vec3 d;
      layout.pixel_direction(i, j, &d);
      dirs[n] = d;
      const double omega = layout.solid_angle(i, j);
      const auto orig = value(p);
      std::array<double, 3> fill = fill_at(d, samples, level);
      std::array<double, 3> removed{};
      for (int ch = 0; ch < 3; ++ch) {
        // Never above the original: the removed part is ≥ 0, so a light never takes negative energy.
        fill[ch] = std::min<double>(std::max(0.0, fill[ch]), orig[ch]);
        if (!(orig[ch] >= 0.0)) fill[ch] = orig[ch];
        removed[ch] = orig[ch] - fill[ch];
        c.filled[n][ch] = static_cast<float>(fill[ch]);
        c.removed_rgb_sr[ch] += removed[ch] * omega;
        max_channel = std::max<double>(max_channel, orig[ch]);
      }
      const double dy = luminance(removed);
      dy_omega[n] = dy * omega;
      if (chroma) {
        const std::uint8_t* code = map.chroma_of(p);
        red_sum += dy * omega * chroma_ratio(code[0]);
        blue_sum += dy * omega * chroma_ratio(code[1]);
      }
      c.removed_y_sr += dy * omega;
      c.removed_up_sr += dy * layout.up_weight(i, j);
      v += d * (dy * omega);
      omega_sum += omega;
      fill_y_omega += luminance(fill) * omega;
    }
    Light& l = c.light;
    const double vlen = v.length();
    Vec3 peak_dir;
    layout.pixel_direction(r.peak_x, r.peak_y, &peak_dir);
    l.direction = vlen > 0.0 ? v / vlen : peak_dir;
    azimuth_elevation_deg(l.direction, &l.azimuth_deg, &l.elevation_deg);
    // Why |Σ ΔY Ω d| and not Σ ΔY Ω: a directional light along the centroid then gives every
    // normal that sees the whole source exactly what the removed pixels gave it (they differ by
    // 1 − cos of the source's size: 10⁻⁵ for the sun).
    l.illuminance_lux = vlen * k;
    const double scale = c.removed_y_sr > 0.0 ? vlen / c.removed_y_sr : 0.0;
    if (chroma && c.removed_y_sr > 0.0) {
      // The removed light's colour from the source pixels' own (bright pixels are mostly source).
      const double red = red_sum / c.removed_y_sr, blue = blue_sum / c.removed_y_sr;
      const double green = w[1] > 0.0 ? std::max(0.0, (1.0 - w[0] * red - w[2] * blue) / w[1]) : 0.0;
      c.removed_rgb_sr = {red * c.removed_y_sr, green * c.removed_y_sr, blue * c.removed_y_sr};
    }
    for (int ch = 0; ch < 3; ++ch) {
      l.rgb_irradiance[ch] = c.removed_rgb_sr[ch] * scale;
      c.colour[ch] = c.removed_y_sr > 0.0 ? c.removed_rgb_sr[ch] / c.removed_y_sr : 0.0;
    }
    l.solid_angle_sr = omega_sum;
    l.angular_radius_deg = std::acos(std::clamp(1.0 - omega_sum / (2.0 * kPi), -1.0, 1.0)) / kDeg;
    l.pixels = static_cast<int>(pixels.size());
    l.peak_nits = map.lum(static_cast<std::int64_t>(r.peak_y) * width + r.peak_x) * k;
    l.saturated = defects.clipped() && max_channel >= clip_level;
    if (l.saturated) {
      std::string why;
      l.saturated = clipped_in_capture(l, defects, &why);
      l.extra["saturation"] = why;
    }
    double spread2 = 0.0;
    for (std::size_t n = 0; n < dirs.size(); ++n) {
      const double a = std::atan2(dirs[n].cross(l.direction).length(), dirs[n].dot(l.direction));
      spread2 += dy_omega[n] * a * a;
    }
    c.spread_deg = c.removed_y_sr > 0.0 ? std::sqrt(spread2 / c.removed_y_sr) / kDeg : 0.0;
    c.fill_nits = omega_sum > 0.0 ? fill_y_omega / omega_sum * k : 0.0;
    c.contrast = l.peak_nits / std::max(segments[r.segment].level_nits, 1.0);
    out.push_back(std::move(c));
  }
  return out;
}

void classify_sources(std::vector<CutSource>* sources, double sky_horizontal_lux, double total_horizontal_lux,
                      const ExtractOptions& o) {
  auto& s = *sources;
  std::stable_sort(s.begin(), s.end(), [](const CutSource& a, const CutSource& b) {
    return a.light.illuminance_lux > b.light.illuminance_lux;
  });
  s.erase(std::remove_if(s.begin(), s.end(),
                         [&](const CutSource& c) {
                           return !(c.light.illuminance_lux > 0.0) || c.light.illuminance_lux < o.min_illuminance_lux;
                         }),
          s.end());

  // A source bordering one of a third of its strength or more is a piece of a larger bright
  // area (sky through a roof, a window) that the radius split; the sun's own glare beyond R
  // gives bordering pieces of 1–2 % of it.
  auto part_of_area = [&](const CutSource& c) {
    for (const auto& m : s)
      if (std::find(c.borders.begin(), c.borders.end(), m.region) != c.borders.end() &&
          m.light.illuminance_lux * kSunDominance >= c.light.illuminance_lux)
        return true;
    return false;
  };
  auto compact = [&](const CutSource& c) { return c.spread_deg <= kSunSpreadMaxDeg && !part_of_area(c); };
  // The candidate: the strongest compact source above the horizon, a saturated one first (the
  // clip is direct evidence, and what the camera kept of a clipped sun may be less than a piece
  // of bright sky gives). If it fails a test there is no sun: the sun, when a probe shows it, is
  // that source. A saturated candidate's colour is not judged (what the clip left: its white
  // minus the sky around it), and its dominance only over its rivals: sources that are neutral
  // or warm, saturated, or peak at half its clip level or more (a lamp clipped in one channel).
  // Why: it keeps only a lower bound of its energy, which pieces of blue sky between leaves,
  // well below the clip, may exceed; a second clipped lamp is a rival whatever its colour.
  auto neutral_or_warm = [](const CutSource& c) {
    const double r = std::max(c.colour[0], 1e-12);
    return c.colour[2] / r <= kSunBlueMax && c.colour[1] / r <= kSunBlueMax;
  };
  int sun = -1;
  std::string refused;
  int candidate = -1;
  for (bool saturated : {true, false}) {
    for (std::size_t n = 0; n < s.size() && candidate < 0; ++n)
      if (s[n].light.elevation_deg > 0.0 && s[n].light.saturated == saturated && compact(s[n]))
        candidate = static_cast<int>(n);
    if (candidate >= 0) break;
  }
  if (candidate >= 0) {
    const int n = candidate;
    const CutSource& c = s[n];
    const bool sat = c.light.saturated;
    const double r = std::max(c.colour[0], 1e-12);
    const double blue = c.colour[2] / r, green = c.colour[1] / r;
    double next = 0.0;
    for (std::size_t m = 0; m < s.size(); ++m)
      if (static_cast<int>(m) != n && (!sat || s[m].light.saturated || neutral_or_warm(s[m]) ||
                                       s[m].light.peak_nits >= 0.5 * c.light.peak_nits))
        next = std::max(next, s[m].light.illuminance_lux);
    const double dominance = next > 0.0 ? c.light.illuminance_lux / next : INFINITY;
    const double prominence = sky_horizontal_lux > 0.0 ? c.light.illuminance_lux / sky_horizontal_lux : INFINITY;
    const std::string what = sat ? "the strongest saturated compact source above the horizon "
                                 : "the strongest compact source above the horizon ";
    if (!sat && (blue > kSunBlueMax || green > kSunBlueMax))
      refused = what + "is not neutral or warm (b/r " + format_fixed(blue, 2) + ", g/r " + format_fixed(green, 2) + " > " +
                format_fixed(kSunBlueMax, 2) + "): sky or a window, not the sun";
    else if (c.contrast < kSunContrastMin && !c.light.saturated)
      refused = what + "stands only " + format_fixed(c.contrast, 0) + "× above its sky (< " + format_fixed(kSunContrastMin, 0) +
                "): a bright speck, not the sun";
    else if (prominence < kSunProminenceMin && !c.light.saturated)
      refused = what + "gives only " + format_fixed(100.0 * prominence, 2) + " % of the sky's horizontal illuminance (< " +
                format_fixed(100.0 * kSunProminenceMin, 0) + " %): too weak to be the sun";
    else if (dominance < kSunDominance)
      refused = what + "gives only " + format_fixed(dominance, 2) + "× the next " + (sat ? "rival " : "") +
                "source (< " + format_fixed(kSunDominance, 0) + "): lamps or clouds, not one sun";
    else {
      sun = n;
      s[n].light.kind = "sun";
      s[n].light.extra["kind_reason"] =
          sat ? "strongest saturated compact source above the horizon (spread " + format_fixed(c.spread_deg, 2) + "°), " +
                    (std::isfinite(dominance) ? format_fixed(dominance, 1) + "× the next rival source"
                                              : "no rival source")
              : "strongest compact source above the horizon (spread " + format_fixed(c.spread_deg, 2) +
                    "°), neutral or warm (b/r " + format_fixed(blue, 2) + "), " + format_fixed(c.contrast, 0) +
                    "× its sky, " + format_fixed(100.0 * prominence, 1) + " % of the sky's illuminance, " +
                    (std::isfinite(dominance) ? format_fixed(dominance, 1) + "× the next source" : "the only source");
    }
  }
  std::vector<char> keep(s.size(), 1);
  for (std::size_t n = 0; n < s.size(); ++n) {
    CutSource& c = s[n];
    c.light.extra["spread_deg"] = c.spread_deg;
    c.light.extra["contrast"] = c.contrast;
    c.light.extra["segment_level_nits"] = c.segment_level_nits;
    if (static_cast<int>(n) == sun) continue;
    c.light.kind = "bright-source";
    const bool area = part_of_area(c), wide = c.spread_deg > kSunSpreadMaxDeg;
    const double pixel_deg = c.light.pixels > 0 ? std::sqrt(c.light.solid_angle_sr / c.light.pixels) / kDeg : 0.0;
    const bool lamp_sized = c.spread_deg <= std::max(kLightSpreadMaxDeg, 2.0 * pixel_deg);
    std::string why;
    if (c.light.elevation_deg <= 0.0) why = "below the horizon";
    else if (area) why = "part of a larger bright area (borders a source of similar strength)";
    else if (wide)
      why = "not compact (spread " + format_fixed(c.spread_deg, 2) + "° > " + format_fixed(kSunSpreadMaxDeg, 1) + "°)";
    else if (sun >= 0) why = "weaker than the sun";
    else why = refused;
    c.light.extra["kind_reason"] = why;
    // The compact rule: a light costs the renderer a shadow ray at every vertex, and an area
    // is not at infinity in one direction; the map's importance sampling renders extended and
    // weak sources as well from the map.
    const double total_share = total_horizontal_lux > 0.0 ? c.light.illuminance_lux / total_horizontal_lux : INFINITY;
    if (o.sources == SourcePolicy::kCompact && (area || !lamp_sized || total_share < o.min_share)) keep[n] = 0;
  }
  std::vector<CutSource> kept;
  kept.reserve(s.size());
  for (std::size_t n = 0; n < s.size(); ++n)
    if (keep[n] && static_cast<int>(kept.size()) < o.max_lights) kept.push_back(std::move(s[n]));
  s.swap(kept);
}

void apply_cut(const std::vector<CutSource>& sources, Image* img) {
  for (const auto& c : sources)
    for (std::size_t n = 0; n < c.pixels.size(); ++n) {
      const std::int64_t p = c.pixels[n];
      img->plane(0)[p] = c.filled[n][0];
      img->plane(1)[p] = c.filled[n][1];
      img->plane(2)[p] = c.filled[n][2];
    }
}

namespace {

ExtractResult finish(const LuminanceMap& map, const Image* img, const Layout& layout,
                     const std::array<double, 3>& weights, const DefectReport& defects,
                     const ExtractOptions& o) {
  ExtractResult res;
  res.segments = segment_coefficients(map, layout, o);
  if (!map_covers_search(map, res.segments, defects, o)) {
    res.map_incomplete = true;
    return res;
  }
  const auto regions = find_sources(map, layout, res.segments, defects, o);
  res.regions_found = static_cast<int>(regions.size());
  res.sources = cut_sources(map, img, layout, weights, regions, res.segments, defects, o);
  res.sky_horizontal_lux_before = map.up_units * o.nits_per_unit;
  // The sky the sun is judged against: the map without every source found (the kept ones are a
  // subset, and the difference is the weak ones).
  double removed_all = 0.0;
  for (const auto& c : res.sources) removed_all += c.removed_up_sr;
  classify_sources(&res.sources, (map.up_units - removed_all) * o.nits_per_unit, map.up_units * o.nits_per_unit, o);
  double removed_up = 0.0;
  for (const auto& c : res.sources) {
    removed_up += c.removed_up_sr;
    res.lights_horizontal_lux += c.light.horizontal_illuminance_lux();
  }
  res.sky_horizontal_lux_after = (map.up_units - removed_up) * o.nits_per_unit;
  for (const auto& c : res.sources)
    if (c.light.kind == "sun" && res.sky_horizontal_lux_after > 0.0)
      res.sun_sky_ratio = c.light.horizontal_illuminance_lux() / res.sky_horizontal_lux_after;
  return res;
}

}  // namespace

ExtractResult extract_sources(Image* img, const Layout& layout, const std::array<double, 3>& weights,
                              const DefectReport& defects, const ExtractOptions& o, bool cut,
                              const LuminanceMap* given) {
  LuminanceMap own;
  if (!given) luminance_map(*img, layout, weights, o.threads, &own);
  ExtractResult res = finish(given ? *given : own, img, layout, weights, defects, o);
  if (res.map_incomplete) {
    // A sparse map that dropped tiles the search needs: the whole map, from the image.
    luminance_map(*img, layout, weights, o.threads, &own);
    res = finish(own, img, layout, weights, defects, o);
  }
  if (cut) apply_cut(res.sources, img);
  return res;
}

ExtractResult analyse_sources(const LuminanceMap& map, const Layout& layout,
                              const std::array<double, 3>& weights, const DefectReport& defects,
                              const ExtractOptions& o) {
  return finish(map, nullptr, layout, weights, defects, o);
}

}  // namespace probe
