#include "probe/sky/sky_render.h"

#include "probe/colour/colorspace.h"
#include "probe/core/error.h"
#include "probe/core/math.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>
#include <utility>

namespace probe {
namespace {

// Nominal angular size of a pixel (radians): the side of a square of the mean solid angle.
double nominal_pixel_angle(const Layout& layout) {
  return std::sqrt(4.0 * kPi / (static_cast<double>(layout.width()) * layout.height()));
}

// Deterministic per-pixel random numbers (SplitMix64), so threads never change a result.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double uniform01(std::uint64_t key) { return (mix(key) >> 11) * (1.0 / 9007199254740992.0); }
double gaussian(std::uint64_t key) {
  // Why Box–Muller: two uniforms per value, exact normal, no state to share between threads.
  const double u1 = std::max(uniform01(key * 2 + 1), 1e-300), u2 = uniform01(key * 2 + 2);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// Smooth value noise over (azimuth, elevation) in cells of `cell` radians, in [0, 1].
double value_noise(double az, double el, double cell, std::uint32_t seed) {
  const double u = (az + kPi) / cell, v = (el + kPi / 2) / cell;
  const long iu = static_cast<long>(std::floor(u)), iv = static_cast<long>(std::floor(v));
  const double fu = u - iu, fv = v - iv;
  const long period = static_cast<long>(std::lround(2.0 * kPi / cell));
  auto at = [&](long a, long b) {
    a = ((a % period) + period) % period;
    return uniform01((static_cast<std::uint64_t>(seed) << 40) ^ (static_cast<std::uint64_t>(a) << 20) ^
                     static_cast<std::uint64_t>(b));
  };
  const double su = fu * fu * (3 - 2 * fu), sv = fv * fv * (3 - 2 * fv);
  return (at(iu, iv) * (1 - su) + at(iu + 1, iv) * su) * (1 - sv) +
         (at(iu, iv + 1) * (1 - su) + at(iu + 1, iv + 1) * su) * sv;
}

}  // namespace

std::vector<DiskCoverage> disk_coverage(const Layout& layout, const Vec3& centre_in, double radius) {
  const Vec3 c = centre_in.normalized();
  const double pix = nominal_pixel_angle(layout);
  // Candidate pixels: flood from the centre's pixel over sphere neighbours, keeping every pixel
  // whose centre lies within the disk plus the pixel's own half-diagonal. Why not a grid of
  // directions: lat-long pixels near a pole are 1/cos(e) times narrower than they are tall, so
  // any fixed grid skips columns there and leaves the disk in stripes.
  std::set<std::pair<int, int>> candidates;
  {
    double x = 0, y = 0;
    layout.image_point(c, &x, &y);
    const int w = layout.width(), h = layout.height();
    std::vector<std::int64_t> queue{static_cast<std::int64_t>(std::clamp(static_cast<int>(y), 0, h - 1)) * w +
                                    std::clamp(static_cast<int>(x), 0, w - 1)};
    std::set<std::int64_t> seen(queue.begin(), queue.end());
    std::vector<std::int64_t> around;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int i = static_cast<int>(queue[head] % w), j = static_cast<int>(queue[head] / w);
      Vec3 d;
      if (!layout.pixel_direction(i, j, &d)) continue;
      double half_diagonal = 0.0;
      for (int corner = 0; corner < 4; ++corner) {
        Vec3 e;
        if (layout.direction(i + (corner & 1), j + (corner >> 1), &e))
          half_diagonal = std::max(half_diagonal, std::acos(std::clamp(d.dot(e), -1.0, 1.0)));
      }
      if (half_diagonal == 0.0) half_diagonal = std::sqrt(layout.solid_angle(i, j));
      if (std::acos(std::clamp(d.dot(c), -1.0, 1.0)) > radius + half_diagonal + 1e-9 && head > 0) continue;
      candidates.insert({i, j});
      around.clear();
      sphere_neighbours(layout, i, j, &around);
      for (auto n : around)
        if (seen.insert(n).second) queue.push_back(n);
    }
  }
  // Coverage by sub-sampling each candidate finely enough to resolve the disk's edge.
  const int sub = std::clamp(static_cast<int>(std::ceil(8.0 * pix / radius)), 4, 64);
  const double cos_r = std::cos(radius);
  std::vector<DiskCoverage> out;
  double covered = 0.0;
  for (const auto& [i, j] : candidates) {
    int inside = 0, valid = 0;
    for (int sj = 0; sj < sub; ++sj)
      for (int si = 0; si < sub; ++si) {
        Vec3 d;
        if (!layout.direction(i + (si + 0.5) / sub, j + (sj + 0.5) / sub, &d)) continue;
        ++valid;
        inside += d.dot(c) >= cos_r;
      }
    if (inside == 0) continue;
    const double cov = static_cast<double>(inside) / valid;
    out.push_back({i, j, cov});
    covered += cov * layout.solid_angle(i, j);
  }
  // Why normalise: sub-sampling estimates each pixel's share to ~1/sub²; scaling makes the total
  // exactly the disk's solid angle, so the disk's energy is exact at any resolution.
  const double disk = 2.0 * kPi * (1.0 - cos_r);
  if (covered > 0.0)
    for (auto& p : out) p.coverage *= disk / covered;
  return out;
}

SkyTruth render_sky(const Layout& layout, const SkyRenderSpec& s, Image* img) {
  if (s.sun_direction.y < 0.0) throw UsageError("the sun must not be below the horizon");
  if (!(s.zenith_luminance_nits >= 0.0) || !(s.nits_per_unit > 0.0) || !(s.sun_direct_normal_lux >= 0.0))
    throw UsageError("sky scales must be non-negative and nits per unit positive");
  if (!(s.ground_albedo >= 0.0 && s.ground_albedo <= 1.0)) throw UsageError("ground albedo must be in [0, 1]");
  const SkyModel model(s.sky, s.sun_direction);
  SkyTruth t;
  t.horizontal_factor_sr = model.horizontal_factor_sr();
  t.sky_horizontal_lux = s.zenith_luminance_nits * t.horizontal_factor_sr;
  const Vec3 sun = s.sun_direction.normalized();
  t.sun_horizontal_lux = s.sun_direct_normal_lux * sun.y;
  t.ground_luminance_nits = s.ground_albedo * (t.sky_horizontal_lux + t.sun_horizontal_lux) / kPi;
  t.sun_solid_angle_sr = 2.0 * kPi * (1.0 - std::cos(s.sun_angular_radius_rad));

  const int w = layout.width(), h = layout.height();
  *img = Image::uninitialized(w, h);
  const double k = 1.0 / s.nits_per_unit;
  // Colours scaled to a luminance of exactly 1 in the output's (default Rec.709) primaries, so
  // that the photometry of the map is the model's.
  const auto wts = luminance_weights(Chromaticities{});
  auto unit = [&](const std::array<double, 3>& c) {
    const double y = wts[0] * c[0] + wts[1] * c[1] + wts[2] * c[2];
    return std::array<double, 3>{c[0] / y, c[1] / y, c[2] / y};
  };
  const auto sky_rgb = unit(s.sky_rgb), sun_rgb = unit(s.sun_rgb), ground_rgb = unit(s.ground_rgb);
  // Why 2×2 below 4k: the circumsolar peak varies within a coarse pixel; above 4k the centre
  // sample is within 1e-5 of the pixel mean and costs a quarter.
  const int ss = w >= 4096 ? 1 : 2;
  ProgressCounter rows(s.progress, "rendering", "rows", h);
  std::mutex rows_mu;  // strips finish on the workers; the sink is called from one at a time
  parallel_row_strips(h, s.threads, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < w; ++i) {
        double sky = 0.0, ground = 0.0;
        int n = 0;
        for (int b = 0; b < ss; ++b)
          for (int a = 0; a < ss; ++a) {
            Vec3 d;
            if (!layout.direction(i + (a + 0.5) / ss, j + (b + 0.5) / ss, &d)) continue;
            ++n;
            if (d.y >= 0.0) sky += model.relative_luminance(d);
            else ground += 1.0;
          }
        const double ls = n ? s.zenith_luminance_nits * sky / n * k : 0.0;
        const double lg = n ? t.ground_luminance_nits * ground / n * k : 0.0;
        for (int c = 0; c < 3; ++c)
          img->at(c, i, j) = static_cast<float>(ls * sky_rgb[c] + lg * ground_rgb[c]);
      }
    if (s.progress) {
      std::lock_guard<std::mutex> lock(rows_mu);
      rows.advance(j1 - j0);
    }
  });
  if (s.sun_direct_normal_lux > 0.0) {
    const auto disk = disk_coverage(layout, sun, s.sun_angular_radius_rad);
    // Σ L·Ω over the disk = E_dn: L = E_dn / Ω_disk where the disk covers a pixel.
    const double l_sun = s.sun_direct_normal_lux / t.sun_solid_angle_sr;
    for (const DiskCoverage& p : disk)
      for (int c = 0; c < 3; ++c)
        img->at(c, p.x, p.y) += static_cast<float>(l_sun * p.coverage * k * sun_rgb[c]);
    t.sun_pixels = static_cast<int>(disk.size());
    t.sun_luminance_nits = l_sun;
  }
  img->meta.layout = std::string(layout_name(layout.kind()));
  img->meta.nits_per_unit = s.nits_per_unit;
  return t;
}

void apply_defects(const Layout& layout, const CaptureDefects& d, double ground_value, Image* img) {
  const int w = layout.width(), h = layout.height();
  const double gain = std::exp2(d.exposure_ev);
  // A skyline: buildings 4°–16° wide, each between 30 % and 100 % of the height.
  std::vector<double> skyline;
  if (d.buildings_deg > 0.0) {
    skyline.assign(360, 0.0);
    std::uint64_t key = d.seed * 7919ull;
    for (int a = 0; a < 360;) {
      const int width = 4 + static_cast<int>(uniform01(++key) * 13);
      const double height = d.buildings_deg * (0.3 + 0.7 * uniform01(++key));
      for (int k = 0; k < width && a < 360; ++k) skyline[a++] = height * kPi / 180.0;
    }
  }
  parallel_row_strips(h, 0, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < w; ++i) {
        Vec3 dir;
        if (!layout.direction(i + 0.5, j + 0.5, &dir)) continue;
        const double el = std::asin(std::clamp(dir.y, -1.0, 1.0));
        const double az = std::atan2(dir.x, -dir.z);
        bool occluded = false;
        double occluder = ground_value;
        if (!skyline.empty() && el > 0.0) {
          const int a = std::clamp(static_cast<int>((az + kPi) * 180.0 / kPi), 0, 359);
          if (el < skyline[a]) occluded = true, occluder = 0.5 * ground_value;
        }
        if (!occluded && d.trees_fraction > 0.0 && el > 0.0 && el < kPi / 3) {
          // Foliage thins out with elevation: dense near the horizon, none above 60°.
          const double density = d.trees_fraction * 2.0 * (1.0 - el / (kPi / 3));
          if (value_noise(az, el, 3.0 * kPi / 180.0, d.seed) < density) occluded = true, occluder = 0.3 * ground_value;
        }
        const std::uint64_t key = (static_cast<std::uint64_t>(d.seed) << 42) ^
                                  (static_cast<std::uint64_t>(j) * w + i) * 3;
        for (int c = 0; c < 3; ++c) {
          double v = occluded ? occluder : img->at(c, i, j);
          v *= gain;
          if (d.noise_sigma > 0.0) v = std::max(0.0, v * (1.0 + d.noise_sigma * gaussian(key + c)));
          if (d.clip_max > 0.0) v = std::min(v, d.clip_max);
          img->at(c, i, j) = static_cast<float>(v);
        }
      }
  });
}

}  // namespace probe
