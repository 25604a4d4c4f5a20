#include "probe/sun/bake.h"

#include "probe/core/error.h"
#include "probe/sky/sky_render.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>

namespace probe {
namespace {
}  // namespace

BakedDisk bake_light(const Light& light, double radius_rad, const Layout& layout,
                     const std::array<double, 3>& weights, double nits_per_unit, Image* img) {
  if (!(radius_rad > 0.0 && radius_rad <= 20.0 * kDeg))
    throw UsageError("the disk's angular radius must be within (0°, 20°]");
  if (!(nits_per_unit > 0.0)) throw UsageError("nits per unit must be positive");
  std::array<double, 3> colour = light.rgb_irradiance;
  if (colour[0] < 0.0 || colour[1] < 0.0 || colour[2] < 0.0)
    throw DataError("", "the light's rgb_irradiance has a negative channel: its colour cannot be baked");
  if (!(colour[0] > 0.0 || colour[1] > 0.0 || colour[2] > 0.0)) colour = {1.0, 1.0, 1.0};
  const double y = weights[0] * colour[0] + weights[1] * colour[1] + weights[2] * colour[2];
  if (!(y > 0.0)) throw DataError("", "the light's rgb_irradiance has no luminance: its colour cannot be baked");
  for (double& v : colour) v /= y;  // luminance 1

  const auto disk = disk_coverage(layout, light.direction, radius_rad);
  // Why the vector sum: probe-sun-extract measures a source's E⊥ as |Σ L·Ω·d|, so a disk scaled
  // on it is extracted again as the same light; Σ L·Ω alone differs by ~r²/4 (5e-6 for the sun).
  Vec3 v(0.0, 0.0, 0.0);
  for (const DiskCoverage& p : disk) {
    Vec3 d;
    if (!layout.pixel_direction(p.x, p.y, &d)) continue;
    v += d * (p.coverage * layout.solid_angle(p.x, p.y));
  }
  BakedDisk b;
  b.radius_deg = radius_rad / kDeg;
  b.solid_angle_sr = 2.0 * kPi * (1.0 - std::cos(radius_rad));
  b.pixels = static_cast<int>(disk.size());
  const double len = v.length();
  if (!(len > 0.0) || !(light.illuminance_lux > 0.0)) return b;
  // Luminance (pixel units) of a fully covered pixel: E⊥ / K spread over |Σ cov·Ω·d|.
  const double l_units = light.illuminance_lux / nits_per_unit / len;
  b.luminance_nits = l_units * nits_per_unit;
  for (int c = 0; c < 3; ++c) b.rgb[c] = l_units * colour[c];
  for (const DiskCoverage& p : disk) {
    for (int c = 0; c < 3; ++c) img->at(c, p.x, p.y) += static_cast<float>(b.rgb[c] * p.coverage);
    b.rows.push_back(p.y);
  }
  std::sort(b.rows.begin(), b.rows.end());
  b.rows.erase(std::unique(b.rows.begin(), b.rows.end()), b.rows.end());
  return b;
}

}  // namespace probe
