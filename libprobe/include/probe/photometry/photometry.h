// Photometry of a probe (docs/conventions.md, Units): the nits-per-unit rules, and one streaming
// pass that integrates luminance and illuminance with each layout's exact pixel weights.
// Every integral here is in pixel units; multiply by nits-per-unit K for cd/m² and lux.
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"

#include <array>
#include <optional>
#include <string>

namespace probe {

// Radiance's luminous efficacy of its "white" (lm/W), the default nits per unit (Radiance
// src/common/color.h WHTEFFICACY).
inline constexpr double kRadianceEfficacy = 179.0;

struct NitsChoice {
  double nits_per_unit = kRadianceEfficacy;  // cd/m² per unit of pixel luminance
  // Which rule applied: "option", "calibrate-lux", "file-probe:nitsPerUnit",
  // "exr-whiteLuminance", "radiance-exposure", "default-179".
  std::string rule = "default-179";
};

// The order (docs/conventions.md, Units): --nits-per-unit K; --calibrate-lux E (needs the upper
// hemisphere's horizontal illuminance in pixel units, horizontal_units); the file's own
// probe:nitsPerUnit (written by our tools, so chains need no flags); EXR whiteLuminance; Radiance
// 179/EXPOSURE; otherwise 179. Throws UsageError for both options at once or non-positive values, and
// DataError when calibration meets a black sky.
NitsChoice choose_nits(const ImageMeta& meta, std::optional<double> option_nits,
                       std::optional<double> calibrate_lux, double horizontal_units);

// Luminance weights for a probe: the OCIO colour space named on the command line, else the
// file's chromaticities, else its probe:colorspace, else linear Rec.709. `source` says which.
std::array<double, 3> probe_luminance_weights(const ImageMeta& meta,
                                              const std::optional<std::string>& colorspace,
                                              std::string* source = nullptr);

// Integrals over a probe, accumulated strip by strip (rows in order, top to bottom).
class PhotometryPass {
 public:
  // weights: RGB → luminance. normal: extra surface normal to integrate illuminance on (world
  // frame), besides up and down.
  PhotometryPass(const Layout& layout, const std::array<double, 3>& weights,
                 std::optional<Vec3> normal = std::nullopt);
  // Rows y0 … y0+n−1; mask (optional, n × width values) keeps pixels where it is > 0.
  void add_rows(int y0, int n, const float* r, const float* g, const float* b,
                const float* mask = nullptr);

  // ∫ Y cos θ dΩ over the upper hemisphere, on an upward normal (horizontal illuminance / K).
  double horizontal_up() const { return up_; }
  // ∫ Y |cos θ| dΩ over the lower hemisphere, on a downward normal.
  double horizontal_down() const { return down_; }
  // ∫ Y max(0, n·d) dΩ for the extra normal (pixel-centre direction, exact solid angle).
  double normal_illuminance() const { return normal_; }
  // ∫ Y dΩ and ∫ dΩ over the whole sphere and the upper hemisphere (pixels mostly above 0°).
  double luminance_integral() const { return sum_l_; }
  double solid_angle() const { return sum_omega_; }
  double upper_luminance_integral() const { return sum_l_up_; }
  double upper_solid_angle() const { return sum_omega_up_; }
  double mean_luminance() const { return sum_omega_ > 0 ? sum_l_ / sum_omega_ : 0.0; }
  double upper_mean_luminance() const { return sum_omega_up_ > 0 ? sum_l_up_ / sum_omega_up_ : 0.0; }

 private:
  const Layout& layout_;
  std::array<double, 3> w_;
  std::optional<Vec3> normal_dir_;
  double up_ = 0, down_ = 0, normal_ = 0;
  double sum_l_ = 0, sum_omega_ = 0, sum_l_up_ = 0, sum_omega_up_ = 0;
};

// What a map holds around direction d (world, unit) beyond its surroundings: ∫ (Y − Y_ring)
// max(0, n·d) dΩ over the pixels within cone_deg of d, Y_ring the mean luminance of the ring from
// cone_deg to 2·cone_deg (pixel units; × K for lux on a surface facing d). A source the map still
// holds there (an uncut or baked sun) stands out; smooth sky gives about 0. Masked pixels count
// for nothing.
double excess_illuminance_in_cone(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                  const Vec3& d, double cone_deg);

// One whole-image pass (convenience for in-memory images).
PhotometryPass measure(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                       std::optional<Vec3> normal = std::nullopt);

}  // namespace probe
