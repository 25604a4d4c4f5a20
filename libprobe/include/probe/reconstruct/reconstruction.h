// A cut probe's sun and sky rebuilt from a standard or fitted sky model calibrated through a sky
// point (Valiev et al. §4, second method; docs/formulas.md §12), given where, when and which way it
// was taken: the steps of probe-reconstruct, each returning what the report shows.
// Invariant: luminances cd/m², illuminances lux; directions world (docs/conventions.md).
#pragma once

#include "probe/capture/capture_context.h"
#include "probe/sky/daylight.h"
#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/photometry/lights.h"
#include "probe/reconstruct/sky_samples.h"
#include "probe/reconstruct/sky_fit.h"
#include "probe/sky/sky_model.h"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// The index of the brightest live (not baked) light of kind "sun" in the document, or -1.
int find_sun(const LightsDocument& doc);

// The sun the solar position puts into the map (capture's position turned by its orientation),
// and how far it is from the extracted one (nullopt: none was extracted). Beyond 10° the
// extracted light is not the sun (a gap in the leaves, a reflection, or a wrong place, time or
// orientation: the warning says which to check) and a new sun goes where the solar position
// puts it, when the time and orientation were given; when either was derived from that light,
// DataError naming `input` (it cannot be both the reference and not the sun).
struct ReconstructedSun {
  Vec3 direction;                    // world, unit
  std::optional<double> difference_deg;  // from the extracted sun, if any
  bool extracted_is_sun = false;     // the extracted sun moves here; else a new light is added
  std::string placed;                // how the sun was placed, for the report
  std::string warning;               // non-empty beyond 2°: for the tool to show
};
ReconstructedSun reconstruct_sun(const CaptureContext& capture, const std::optional<Vec3>& extracted_direction,
                                 const std::string& input);

// The reconstruction's choices (probe-reconstruct's options).
struct ReconstructOptions {
  std::string sky = "cie:12";   // "fit", "fit-type", "ies-clear" or a parse_sky_spec() name
  SkyFitOptions fit;            // the fits' robust loss
  std::optional<IesSky> daylight;  // RP-21 daylight of the sun and the model's sky; default from the model
  std::string sky_point = "auto";        // calibration point "AZ,EL" (map degrees) or "auto"
  std::optional<std::string> sky_pixel;  // calibration pixel "X,Y"
  bool scale_to_model = true;   // the model's absolute daylight sets the scale (else the map's nits)
  ReplaceSky replace = ReplaceSky::kNone;
  double occluder_ratio = 0.8;  // kMasked: pixels below this fraction of the model are occluders
  int samples = 4000;           // sky sample directions
  const std::vector<unsigned char>* mask = nullptr;  // width × height, non-zero = not sky
  bool fits() const { return sky == "fit" || sky == "fit-type"; }
};

// The named model of options.sky; nullopt for the fits. UsageError for an unknown name.
std::optional<SkySpec> named_sky(const ReconstructOptions& options);

// A --mask image as a per-pixel exclusion for `probe`: pixels whose first channel exceeds 0.5 are
// not sky. DataError naming mask_path when its size is not the probe's.
std::vector<unsigned char> sky_mask(const Image& mask, const Image& probe, const std::string& mask_path);

// The probe's sky samples for the sun `sun` (world): sample_sky() without the masked pixels and
// those at the image's largest channel value (clipped).
std::vector<SkySample> probe_sky_samples(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                         double nits_per_unit, const Vec3& sun, const ReconstructOptions& options);

// fit / fit-type: the fitted sky (DataError naming `input` when there is none); named: nullopt.
std::optional<SkyFitResult> fit_probe_sky(const std::vector<SkySample>& samples, const Vec3& sun,
                                          const ReconstructOptions& options, const std::string& input);

struct SkyReconstruction {
  SkySpec spec;                // the model used
  IesSky condition = IesSky::kPartlyCloudy;  // RP-21 daylight of the sun and the model's sky
  SkyPointCalibration calibration;
  std::string calibration_how;  // "--sky-pixel", "--sky-point", "the fit's zenith luminance", "auto"
  bool calibration_point = true;  // the calibration has a point (all but the fit's zenith)
  double model_zenith_nits = 0.0;       // the model's own zenith luminance (cd/m²)
  double model_direct_normal_lux = 0.0; // RP-21 direct normal illuminance of the sun
  double nits_per_unit_in = 0.0;        // the probe's K
  double nits_per_unit = 0.0;           // the output's K
  double sun_illuminance_lux = 0.0;     // the reconstructed sun (normal incidence)
  double sky_zenith_nits = 0.0;         // the output's sky zenith luminance (cd/m²)
  std::vector<int> replaced_rows;       // image rows changed by the sky replacement
  std::size_t replaced_pixels = 0;
  double sky_horizontal_lux = 0.0;      // the output map's horizontal illuminance
};

// Calibrates the model (fitted, else named) through a sky point, scales to the model or the map,
// and replaces sky pixels of *img as asked. `sun` is the reconstructed sun (world) at
// solar_elevation_deg on day_of_year. DataError naming `input` when a fit describes the sky badly
// (median residual over 28 %) or the calibration point is unusable; UsageError for a malformed
// --sky-point or --sky-pixel.
SkyReconstruction reconstruct_sky(Image* img, const Layout& layout, const std::array<double, 3>& weights,
                                  double nits_per_unit, const Vec3& sun, double solar_elevation_deg,
                                  int day_of_year, const std::vector<SkySample>& samples,
                                  const std::optional<SkyFitResult>& fitted, const ReconstructOptions& options,
                                  const std::string& input);

// Rescales the lights document to the reconstruction: every light but the sun (doc->lights
// [sun_index]) from the document's K (its probe's nits_per_unit, else nits_per_unit_in) to the
// output's; the sun to the reconstructed direction and illuminance, keeping its colour (neutral
// for a sun that was not extracted), with its map illuminance and extracted direction (if it had
// one) in its extra; the probe's K and sky illuminance.
// Returns the map's sun illuminance (lux) at the probe's K.
double rescale_lights(LightsDocument* doc, int sun_index, const std::array<double, 3>& weights,
                      const Vec3& sun, const SkyReconstruction& r);

}  // namespace probe
