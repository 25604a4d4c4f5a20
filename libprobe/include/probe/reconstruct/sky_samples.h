// Reconstruction of a probe's sun and sky from a sky model (Valiev et al. §4; docs/formulas.md
// §12): sky samples, calibration through a sky point, and replacing occluded sky by the model (the
// capture's time of day and orientation from the extracted sun: capture_context.h; the whole
// reconstruction: reconstruction.h).
// Invariant: luminances are cd/m² at the probe's nits-per-unit; directions are world
// (docs/conventions.md).
#pragma once

#include "probe/capture/capture_context.h"
#include "probe/sky/daylight.h"
#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/sky/sky_model.h"
#include "probe/capture/solar_position.h"

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// One sky pixel seen by a sample direction.
struct SkySample {
  Vec3 direction;      // the pixel's own direction (unit, world)
  double nits = 0.0;   // its luminance (cd/m²) at the probe's nits per unit
  int x = 0, y = 0;    // the pixel
};

struct SkySampleOptions {
  int count = 4000;                 // sample directions on the upper hemisphere (Fibonacci spiral)
  double min_elevation_deg = 2.0;   // below: horizon pixels, which mix sky and ground
  double sun_exclusion_deg = 5.0;   // samples within this angle of `sun` are dropped
  Vec3 sun{0.0, 1.0, 0.0};          // world direction of the sun
  // Pixels whose largest channel reaches this value are dropped (a clipped sky is no measurement).
  double clip_level = std::numeric_limits<double>::infinity();
  // Optional per-pixel exclusion (width × height, non-zero = not sky), e.g. from --mask.
  const std::vector<unsigned char>* mask = nullptr;
};

// Sky pixels at about `count` directions spread evenly over the upper hemisphere (so that every
// solid angle counts alike, whatever the layout), each pixel at most once. luminance weights:
// RGB → Y; nits_per_unit: the probe's K.
std::vector<SkySample> sample_sky(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                  double nits_per_unit, const SkySampleOptions& options);

// The click: the zenith luminance (cd/m², at the probe's K) that makes the model's relative
// distribution pass through the map's luminance at one sky point.
struct SkyPointCalibration {
  double zenith_nits = 0.0;    // map luminance / model's L/L_z at the point
  Vec3 direction;              // of the point (world)
  int x = 0, y = 0;            // its pixel
  double map_nits = 0.0;       // the map's luminance there
  double model_relative = 0.0; // the model's L/L_z there
  int samples_used = 1;        // auto: how many samples the robust estimate rests on
};
// At a given pixel (DataError when it is not above the horizon or the model is 0 there).
SkyPointCalibration calibrate_at_pixel(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                       double nits_per_unit, const SkyModel& model, int x, int y);
// Automatic: the median of map/model over the samples farther than min_sun_deg from the sun and
// higher than min_elevation_deg, refined to the median of those within a factor 1.25 of it (so
// occluders, which are darker than the sky, and a mismatched corona hardly move it). The point
// reported is the sample whose ratio is nearest the result. DataError without samples.
SkyPointCalibration calibrate_auto(const std::vector<SkySample>& samples, const SkyModel& model,
                                   double min_sun_deg = 10.0, double min_elevation_deg = 10.0);

// The RP-21 daylight condition that goes with a named sky: the CIE clear types 11–15 and the
// 1973 clear sky are "clear"; every other model "partly cloudy" (RP-21's overcast sky has no
// direct sun, and a probe from which a sun was extracted has one).
IesSky daylight_condition(const SkySpec& sky);

// The model's own zenith luminance (cd/m²): the RP-21 sky horizontal illuminance of `condition`
// at the solar altitude, distributed by the model (E_kh / (E_h/L_z)): what probe-sky renders.
double model_zenith_nits(const SkyModel& model, IesSky condition, double solar_altitude_rad);


// Angle between two directions (degrees), need not be unit.
double angle_between_deg(const Vec3& a, const Vec3& b);

enum class ReplaceSky { kNone, kMasked, kAll };
ReplaceSky parse_replace_sky(const std::string& text);  // none, masked, all; UsageError otherwise

// Writes the model's luminance (zenith_nits × L/L_z, in pixel units = / nits_per_unit, with the
// chromaticity `rgb_per_y`, pixel RGB per unit of Y) into sky pixels: kAll every pixel above the
// horizon; kMasked those the mask marks and those darker than occluder_ratio × the model (an
// occluder: tree, building). Returns the rows changed, and the count of pixels in *replaced.
std::vector<int> replace_sky(Image* img, const Layout& layout, const std::array<double, 3>& weights,
                             double nits_per_unit, const SkyModel& model, double zenith_nits,
                             const std::array<double, 3>& rgb_per_y, ReplaceSky mode,
                             const std::vector<unsigned char>* mask, double occluder_ratio,
                             std::size_t* replaced);

// Mean chromaticity of the samples (pixel RGB per unit of Y, weights-consistent): what replaced
// sky pixels get. Grey (1, 1, 1)/Σw when there are none.
std::array<double, 3> sky_chromaticity(const Image& img, const std::array<double, 3>& weights,
                                       const std::vector<SkySample>& samples);

}  // namespace probe
