// Rendering a sky model with a sun disk and a Lambertian ground into any layout, with known
// ground truth (what probe-sky writes), and the capture defects that correctors are tested on.
// The sun disk's energy is exact at any resolution: Σ L·Ω over its pixels equals E_dn.
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/core/progress.h"
#include "probe/sky/sky_model.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace probe {

struct SkyRenderSpec {
  SkySpec sky;
  Vec3 sun_direction{0.0, 1.0, 0.0};  // world frame; y ≥ 0
  double zenith_luminance_nits = 0.0; // absolute scale of the sky
  double sun_direct_normal_lux = 0.0; // 0: no sun disk
  double sun_angular_radius_rad = 0.004651;  // 0.533° / 2
  double ground_albedo = 0.2;         // Lambertian, lit by sun + sky
  double nits_per_unit = 179.0;       // pixel value = cd/m² / nits_per_unit
  // Colours (pixel RGB per cd/m²), scaled by render_sky to a Rec.709 luminance of 1.
  std::array<double, 3> sky_rgb{0.82, 0.98, 1.25};
  std::array<double, 3> sun_rgb{1.04, 1.0, 0.9};
  std::array<double, 3> ground_rgb{1.05, 1.0, 0.85};
  int threads = 0;
  Progress progress;  // rows rendered ("rendering"), if given
};

// What the render holds by construction (all photometric, before defects).
struct SkyTruth {
  double horizontal_factor_sr = 0.0;  // E_h/L_z of the sky model (exact integral)
  double sky_horizontal_lux = 0.0;    // L_z · E_h/L_z
  double sun_horizontal_lux = 0.0;    // E_dn · sin α
  double ground_luminance_nits = 0.0; // ρ (E_sky + E_sun) / π
  double sun_solid_angle_sr = 0.0;    // 2π (1 − cos r)
  double sun_luminance_nits = 0.0;    // mean over the disk as rendered
  int sun_pixels = 0;                 // pixels the disk touches
};

// Fills img (resized to the layout) and returns the truth. Throws UsageError for a sun below the
// horizon or non-positive scales.
SkyTruth render_sky(const Layout& layout, const SkyRenderSpec& spec, Image* img);

// Pixels the sun disk covers, with the fraction of each pixel's solid angle it covers (exact to
// the sub-sampling, normalised so that Σ coverage·Ω is the disk's own solid angle).
struct DiskCoverage {
  int x, y;
  double coverage;
};
std::vector<DiskCoverage> disk_coverage(const Layout& layout, const Vec3& centre, double radius_rad);

// Capture defects, applied in this order: the sun scaled by sun_scale (under-exposure, at render
// time), occluders, the exposure error, multiplicative sensor noise, the camera clip.
struct CaptureDefects {
  double sun_scale = 1.0;          // < 1: under-exposed sun
  double exposure_ev = 0.0;        // whole map × 2^EV
  double noise_sigma = 0.0;        // relative Gaussian noise per channel
  double clip_max = 0.0;           // > 0: channels clipped at this pixel value (camera maximum)
  double buildings_deg = 0.0;      // > 0: a skyline of buildings up to this elevation
  double trees_fraction = 0.0;     // > 0: this fraction of the sky below 60° hidden by foliage
  std::uint32_t seed = 1;
  bool any() const {
    return sun_scale != 1.0 || exposure_ev != 0.0 || noise_sigma > 0.0 || clip_max > 0.0 ||
           buildings_deg > 0.0 || trees_fraction > 0.0;
  }
};

// Applies everything but sun_scale (which render_sky's caller applies by scaling E_dn) to img.
// Occluders take the ground's luminance (ground_nits / nits_per_unit, ground colour).
void apply_defects(const Layout& layout, const CaptureDefects& d, double ground_pixel_value,
                   Image* img);

}  // namespace probe
