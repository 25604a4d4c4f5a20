// Reconstruction helpers (probe/reconstruct/sky_samples.h).
#include "probe/reconstruct/sky_samples.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace probe {

namespace {

double pixel_nits(const Image& img, const std::array<double, 3>& w, double k, int x, int y) {
  return k * (w[0] * img.at(0, x, y) + w[1] * img.at(1, x, y) + w[2] * img.at(2, x, y));
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + m);
  return 0.5 * (lo + hi);
}
}  // namespace

std::vector<SkySample> sample_sky(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                  double nits_per_unit, const SkySampleOptions& o) {
  std::vector<SkySample> out;
  if (o.count <= 0) return out;
  const Vec3 sun = o.sun.normalized();
  const double cos_sun = std::cos(o.sun_exclusion_deg * kDeg);
  const double sin_min = std::sin(o.min_elevation_deg * kDeg);
  const int w = layout.width(), h = layout.height();
  std::set<std::int64_t> seen;
  // Why a Fibonacci spiral: points of equal solid angle (the heights y are uniform in [0, 1], which
  // is area-uniform on the hemisphere by Archimedes), with no pole clustering for any layout.
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int n = 0; n < o.count; ++n) {
    const double yv = (n + 0.5) / o.count;
    const double r = std::sqrt(std::max(0.0, 1.0 - yv * yv));
    const Vec3 d(r * std::cos(golden * n), yv, r * std::sin(golden * n));
    double px = 0, py = 0;
    layout.image_point(d, &px, &py);
    const int i = std::clamp(static_cast<int>(px), 0, w - 1), j = std::clamp(static_cast<int>(py), 0, h - 1);
    Vec3 pd;
    if (!layout.pixel_direction(i, j, &pd)) continue;
    if (pd.y < sin_min || pd.dot(sun) > cos_sun) continue;
    const std::int64_t key = static_cast<std::int64_t>(j) * w + i;
    if (o.mask && (*o.mask)[key]) continue;
    const double m = std::max({img.at(0, i, j), img.at(1, i, j), img.at(2, i, j)});
    if (m >= o.clip_level) continue;
    if (!seen.insert(key).second) continue;
    SkySample s;
    s.direction = pd;
    s.nits = pixel_nits(img, weights, nits_per_unit, i, j);
    s.x = i;
    s.y = j;
    out.push_back(s);
  }
  return out;
}

SkyPointCalibration calibrate_at_pixel(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                       double nits_per_unit, const SkyModel& model, int x, int y) {
  if (x < 0 || y < 0 || x >= layout.width() || y >= layout.height())
    throw DataError("", "sky pixel " + std::to_string(x) + "," + std::to_string(y) + " is outside the " +
                            std::to_string(layout.width()) + "x" + std::to_string(layout.height()) + " probe");
  SkyPointCalibration c;
  if (!layout.pixel_direction(x, y, &c.direction) || c.direction.y <= 0.0)
    throw DataError("", "sky pixel " + std::to_string(x) + "," + std::to_string(y) + " is not above the horizon");
  c.x = x;
  c.y = y;
  c.map_nits = pixel_nits(img, weights, nits_per_unit, x, y);
  c.model_relative = model.relative_luminance(c.direction);
  if (!(c.model_relative > 0.0)) throw DataError("", "the sky model is 0 at the chosen sky point");
  if (!(c.map_nits > 0.0)) throw DataError("", "the probe is black at the chosen sky point");
  c.zenith_nits = c.map_nits / c.model_relative;
  return c;
}

SkyPointCalibration calibrate_auto(const std::vector<SkySample>& samples, const SkyModel& model,
                                   double min_sun_deg, double min_elevation_deg) {
  const double cos_sun = std::cos(min_sun_deg * kDeg), sin_min = std::sin(min_elevation_deg * kDeg);
  std::vector<double> ratio;
  std::vector<const SkySample*> used;
  for (const auto& s : samples) {
    if (s.direction.y < sin_min || s.direction.dot(model.sun_direction()) > cos_sun || !(s.nits > 0.0)) continue;
    const double rel = model.relative_luminance(s.direction);
    if (!(rel > 0.0)) continue;
    ratio.push_back(s.nits / rel);
    used.push_back(&s);
  }
  if (ratio.empty())
    throw DataError("", "no visible sky pixel more than " + std::to_string(static_cast<int>(min_sun_deg)) +
                            " degrees from the sun and above " + std::to_string(static_cast<int>(min_elevation_deg)) +
                            " degrees elevation to calibrate on: give --sky-point AZ,EL or --sky-pixel X,Y");
  const double first = median_of(ratio);
  std::vector<double> near;
  for (double r : ratio)
    if (r > first / 1.25 && r < first * 1.25) near.push_back(r);
  const double z = near.empty() ? first : median_of(near);
  std::size_t best = 0;
  for (std::size_t n = 1; n < ratio.size(); ++n)
    if (std::abs(std::log(ratio[n] / z)) < std::abs(std::log(ratio[best] / z))) best = n;
  SkyPointCalibration c;
  c.zenith_nits = z;
  c.direction = used[best]->direction;
  c.x = used[best]->x;
  c.y = used[best]->y;
  c.map_nits = used[best]->nits;
  c.model_relative = model.relative_luminance(c.direction);
  c.samples_used = static_cast<int>(near.empty() ? ratio.size() : near.size());
  return c;
}

IesSky daylight_condition(const SkySpec& sky) {
  if (sky.kind == SkyKind::kCie1973Clear) return IesSky::kClear;
  if (sky.kind == SkyKind::kCieGeneral && sky.cie_type >= 11) return IesSky::kClear;
  return IesSky::kPartlyCloudy;
}

double model_zenith_nits(const SkyModel& model, IesSky condition, double solar_altitude_rad) {
  const double f = model.horizontal_factor_sr();
  if (!(f > 0.0)) throw DataError("", "the sky model " + model.spec().name() + " gives no sky illuminance");
  return ies_sky_horizontal_lux(condition, solar_altitude_rad) / f;
}

double angle_between_deg(const Vec3& a, const Vec3& b) {
  // Why atan2 of the cross and dot products: acos loses precision for small angles (0.1° tests).
  return std::atan2(a.cross(b).length(), a.dot(b)) / kDeg;
}

ReplaceSky parse_replace_sky(const std::string& text) {
  if (text == "none") return ReplaceSky::kNone;
  if (text == "masked") return ReplaceSky::kMasked;
  if (text == "all") return ReplaceSky::kAll;
  throw UsageError("--replace-sky must be none, masked or all, not \"" + text + "\"");
}

std::vector<int> replace_sky(Image* img, const Layout& layout, const std::array<double, 3>& weights,
                             double nits_per_unit, const SkyModel& model, double zenith_nits,
                             const std::array<double, 3>& rgb_per_y, ReplaceSky mode,
                             const std::vector<unsigned char>* mask, double occluder_ratio,
                             std::size_t* replaced) {
  std::vector<int> rows;
  std::size_t count = 0;
  if (mode == ReplaceSky::kNone) {
    if (replaced) *replaced = 0;
    return rows;
  }
  const int w = layout.width(), h = layout.height();
  for (int j = 0; j < h; ++j) {
    bool changed = false;
    for (int i = 0; i < w; ++i) {
      Vec3 d;
      if (!layout.pixel_direction(i, j, &d) || d.y <= 0.0) continue;
      const double model_nits = zenith_nits * model.relative_luminance(d);
      bool take = mode == ReplaceSky::kAll;
      if (!take && mask && (*mask)[static_cast<std::size_t>(j) * w + i]) take = true;
      if (!take) take = pixel_nits(*img, weights, nits_per_unit, i, j) < occluder_ratio * model_nits;
      if (!take) continue;
      const double y = model_nits / nits_per_unit;
      for (int c = 0; c < 3; ++c) img->at(c, i, j) = static_cast<float>(y * rgb_per_y[c]);
      changed = true;
      ++count;
    }
    if (changed) rows.push_back(j);
  }
  if (replaced) *replaced = count;
  return rows;
}

std::array<double, 3> sky_chromaticity(const Image& img, const std::array<double, 3>& w,
                                       const std::vector<SkySample>& samples) {
  std::array<double, 3> sum{0, 0, 0};
  for (const auto& s : samples)
    for (int c = 0; c < 3; ++c) sum[c] += img.at(c, s.x, s.y);
  const double y = w[0] * sum[0] + w[1] * sum[1] + w[2] * sum[2];
  if (!(y > 0.0)) {
    const double t = w[0] + w[1] + w[2];
    return {1.0 / t, 1.0 / t, 1.0 / t};
  }
  return {sum[0] / y, sum[1] / y, sum[2] / y};
}

}  // namespace probe
