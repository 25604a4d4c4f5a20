// Lat-long (equirectangular) layout: W × H, W = 2H, row 0 at the zenith (docs/conventions.md).
#include "core/layout_internal.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>

namespace probe::layout_detail {

namespace {

}  // namespace

// Why: the exact band integrals (docs/formulas.md §9), in elevation e:
//   Ω_j  = (2π/W)(sin e_top − sin e_bot)
//   up_j = (2π/W) ∫ sin e cos e de = (π/W)(sin² e_top − sin² e_bot), e clipped at 0,
// evaluated in product form (sin a − sin b = 2 cos((a+b)/2) sin((a−b)/2),
// sin² a − sin² b = sin(a+b) sin(a−b)) so thin polar bands lose no digits to cancellation.
// Angles are built from integer numerators so that rows j and H−1−j are exact mirrors.
void latlong_bands(int width, int height, std::vector<double>* omega, std::vector<double>* up,
                   std::vector<double>* down) {
  const std::size_t h = static_cast<std::size_t>(height);
  omega->assign(h, 0.0);
  up->assign(h, 0.0);
  down->assign(h, 0.0);
  const double two_h = 2.0 * height;
  const double half_band = std::sin(kPi / two_h);
  for (int j = 0; j < height; ++j) {
    const int m = std::min(j, height - 1 - j);  // row counted from the nearer pole
    // cos(e_centre) = sin(θ_centre), θ_centre = π(m + ½)/H.
    (*omega)[j] = 4.0 * kPi / width * std::sin(kPi * (2 * m + 1) / two_h) * half_band;
  }
  for (int j = 0; j < height; ++j) {
    // e_top = π(H − 2j)/(2H), e_bot = π(H − 2j − 2)/(2H), both clipped at the horizon.
    const int top = height - 2 * j;
    const int bot = std::max(top - 2, 0);
    if (top <= 0) break;
    (*up)[j] = kPi / width * std::sin(kPi * (top + bot) / two_h) *
               std::sin(kPi * (top - bot) / two_h);
    (*down)[height - 1 - j] = (*up)[j];
  }
}

bool latlong_direction(int width, int height, double x, double y, Vec3* d) {
  const double phi = kPi * (2.0 * x - width) / width;
  const double e = kPi * (height - 2.0 * y) / (2.0 * height);
  const double cos_e = std::cos(e);
  *d = Vec3(std::sin(phi) * cos_e, std::sin(e), -std::cos(phi) * cos_e);
  return true;
}

void latlong_image_point(int width, int height, const Vec3& d, double* x, double* y) {
  // Why: + 0.0 turns −0 into +0, so the zenith and nadir (d_x = d_z = 0) land on the centre
  // column rather than on the φ = 180° seam.
  const double phi = std::atan2(d.x, -d.z + 0.0);
  const double e = std::atan2(d.y, std::hypot(d.x, d.z));
  *x = width * (0.5 + phi / (2.0 * kPi));
  *y = height * (0.5 - e / kPi);
}

}  // namespace probe::layout_detail
