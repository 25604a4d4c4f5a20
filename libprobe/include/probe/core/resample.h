// Resampling between layouts and sizes that conserves energy: ∫ L dΩ of any region survives to
// within the output pixel size, including a sun smaller than one output pixel, at any size ratio
// (area-weighted, "conservative", remapping with limited linear slopes).
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"

#include <Imath/ImathMatrix.h>

namespace probe {

using Mat3 = Imath::M33d;

struct ResampleOptions {
  // The input direction seen at each output direction: d_in = rotation · d_out (world frame,
  // column vectors). Identity: no rotation.
  Mat3 rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  int threads = 0;  // 0: one per core; the result is bit-identical for every count
};

// Output image in out_layout (its size included); metadata copied from in, layout name updated
// (orientation_deg unchanged: a caller that rotates updates it). Σ L·Ω of each channel equals the
// input's to rounding; masked output pixels are 0. Throws UsageError when in's size is not
// in_layout's.
Image resample(const Image& in, const Layout& in_layout, const Layout& out_layout,
               const ResampleOptions& opt = {});

// Rotation about +Y such that the output map azimuth φ shows the input's φ + deg (so the
// probe's orientation grows by deg). As a turn it is right-handed about −Y, because map azimuth
// grows clockwise seen from above.
Mat3 rotation_about_up(double deg);

// R_yaw · R_pitch · R_roll, all in degrees, for levelling a tilted probe: the output is what a
// camera at the input's centre sees after turning right by yaw (rotation_about_up(yaw)), then
// tilting up by pitch about its own +X (right-handed: the output's centre, −Z, shows the input's
// direction pitch degrees above it), then rolling by roll about its own view axis −Z
// (right-handed about −Z: the output's zenith shows the input's zenith tilted towards +X).
Mat3 rotation_from_euler(double yaw_deg, double pitch_deg, double roll_deg);

}  // namespace probe
