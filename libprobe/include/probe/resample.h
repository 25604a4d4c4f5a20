// Resampling between layouts and sizes that conserves energy: ∫ L dΩ of any region survives to
// within the output pixel size, including a sun smaller than one output pixel.
#pragma once

#include "probe/image.h"
#include "probe/layout.h"

#include <Imath/ImathMatrix.h>

namespace probe {

using Mat3 = Imath::M33d;

struct ResampleOptions {
  // The input direction seen at each output direction: d_in = rotation · d_out (world frame,
  // column vectors). Identity: no rotation.
  Mat3 rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  int threads = 0;  // 0: one per core
};

// Output image in out_layout (its size included); metadata copied from in, layout name updated.
Image resample(const Image& in, const Layout& in_layout, const Layout& out_layout,
               const ResampleOptions& opt = {});

// Rotation about +Y such that the output map azimuth φ shows the input's φ + deg (so the
// probe's orientation grows by deg).
Mat3 rotation_about_up(double deg);

// Rotation from yaw (about +Y, as rotation_about_up), then pitch (about +X) and roll (about −Z,
// the view axis), all in degrees: for levelling a tilted probe.
Mat3 rotation_from_euler(double yaw_deg, double pitch_deg, double roll_deg);

}  // namespace probe
