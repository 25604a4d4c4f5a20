// Baking a directional light back into a probe as a uniform disk of the right size and
// luminance, for renderers that cannot take a directional light. Invariant: the disk carries
// the light's illuminance exactly (|Σ ΔL·Ω·d| = E⊥, as probe-sun-extract measures a source),
// in the light's colour, added on top of what the map holds there.
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/photometry/lights.h"

#include <array>
#include <cstdint>
#include <vector>

namespace probe {

struct BakedDisk {
  double radius_deg = 0;       // angular radius used
  double solid_angle_sr = 0;   // 2π (1 − cos r)
  double luminance_nits = 0;   // of the disk where it covers a whole pixel
  std::array<double, 3> rgb{}; // pixel value added where it covers a whole pixel
  int pixels = 0;              // pixels it touches
  std::vector<int> rows;       // rows it touches, ascending (for patched writes)
};

// Adds light (its direction, illuminance_lux and the colour of its rgb_irradiance; neutral
// when that is zero) to img as a disk of angular radius radius_rad (radians, 0 < r ≤ 20°)
// through disk_coverage. weights: the map's luminance weights; nits_per_unit: its K.
// Throws UsageError for a radius out of range, DataError for a negative channel or a colour without luminance.
BakedDisk bake_light(const Light& light, double radius_rad, const Layout& layout,
                     const std::array<double, 3>& weights, double nits_per_unit, Image* img);

}  // namespace probe
