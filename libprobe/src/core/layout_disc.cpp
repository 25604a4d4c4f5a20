// Mirror ball and angular map: the unit disc inscribed in an N × N image, (u, v) ∈ [−1, 1]² with
// v up; the centre sees −Z, the rim +Z, +X is right of centre and +Y above it
// (docs/conventions.md).
//
// Why (orientation): these are the HDRShop / skylibs formulas. A mirror ball photographed by a
// camera looking along +Z (so that the ball's centre reflects −Z, the camera) has camera-right
// = −X on the right of the photograph: the photograph is this layout flipped left-right, which
// is why HDRShop users "de-mirror" ball images before unwrapping them. Flip raw photographs
// before treating them as mirrorball/angular, or the panorama comes out mirrored (east ↔ west).
// layout_test.cpp pins this with a ray-traced ball.
#include "core/layout_internal.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace probe::layout_detail {

namespace {

// Disc coordinates of pixel (i, j): [u0, u1] × [v0, v1]. Why: integer numerators make pixel
// i and N−1−i exact mirrors (u → −u), so symmetric pixels get bit-identical weights.
struct DiscRect {
  double u0, u1, v0, v1;
};

DiscRect disc_rect(int size, int i, int j) {
  const double n = size;
  return {(2.0 * i - n) / n, (2.0 * i + 2.0 - n) / n, (n - 2.0 * j - 2.0) / n,
          (n - 2.0 * j) / n};
}

// Distance² from the disc centre to the nearest point of the rectangle.
double nearest_r2(const DiscRect& r) {
  const double cu = std::clamp(0.0, r.u0, r.u1);
  const double cv = std::clamp(0.0, r.v0, r.v1);
  return cu * cu + cv * cv;
}

Moments upper_moments(bool angular, int size, double u0, double u1, double v0, double v1) {
  return angular ? angular_upper_moments(u0, u1, v0, v1, angular_gauss_order(size))
                 : ball_upper_moments(u0, u1, v0, v1);
}

}  // namespace

bool disc_direction(bool angular, int size, double x, double y, Vec3* d) {
  const double n = size;
  const double u = (2.0 * x - n) / n;
  const double v = (n - 2.0 * y) / n;
  const double r2 = u * u + v * v;
  if (r2 > 1.0) return false;
  if (!angular) {
    // Why: θ = 2 asin r gives sin θ = 2r√(1−r²) and cos θ = 1 − 2r², so the direction needs
    // one square root and no trigonometry.
    const double w = 2.0 * std::sqrt(1.0 - r2);
    *d = Vec3(w * u, w * v, 2.0 * r2 - 1.0);
    return true;
  }
  const double r = std::sqrt(r2);
  const double theta = kPi * r;
  const double sin_over_r = r > 0.0 ? std::sin(theta) / r : kPi;
  *d = Vec3(sin_over_r * u, sin_over_r * v, -std::cos(theta));
  return true;
}

void disc_image_point(bool angular, int size, const Vec3& d, double* x, double* y) {
  const double rho = std::hypot(d.x, d.y);
  const double theta = std::atan2(rho, -d.z);  // angle from −Z, in [0, π]
  const double r = angular ? theta / kPi : std::sin(0.5 * theta);
  double u = 0.0;
  double v = 0.0;
  if (rho > 0.0) {
    u = r * d.x / rho;
    v = r * d.y / rho;
  } else if (d.z > 0.0) {
    v = 1.0;  // +Z is the whole rim; report its top point
  }
  *x = 0.5 * size * (u + 1.0);
  *y = 0.5 * size * (1.0 - v);
}

namespace {

// Why: the layouts are symmetric under v → −v (d_y → −d_y), so each pixel row is handled as
// upper strips (0 ≤ v0 ≤ v1): the part above the horizon as it is, the part below mirrored,
// whose "up" moment is the pixel's down weight. A row straddling the horizon (odd N) has both.
struct RowStrips {
  double above0, above1;  // empty when above1 <= above0
  double below0, below1;  // mirrored; empty when below1 <= below0
};

RowStrips row_strips(int size, int j) {
  const DiscRect r = disc_rect(size, 0, j);
  // 0.0 − v rather than −v: a mirrored v = 0 must stay +0 (rim angles use atan2).
  return {std::max(r.v0, 0.0), std::max(r.v1, 0.0), std::max(0.0 - r.v1, 0.0),
          std::max(0.0 - r.v0, 0.0)};
}

PixelWeights combine(const Moments& above, const Moments& below) {
  return {above.omega + below.omega, above.up, below.up};
}

}  // namespace

PixelWeights disc_weights(bool angular, int size, int i, int j) {
  const DiscRect r = disc_rect(size, i, j);
  if (nearest_r2(r) >= 1.0) return {};
  const RowStrips s = row_strips(size, j);
  Moments above, below;
  if (s.above1 > s.above0) above = upper_moments(angular, size, r.u0, r.u1, s.above0, s.above1);
  if (s.below1 > s.below0) below = upper_moments(angular, size, r.u0, r.u1, s.below0, s.below1);
  return combine(above, below);
}

void disc_row_weights(bool angular, int size, int j, double* omega, double* up, double* down) {
  const auto store = [&](int i, const PixelWeights& w) {
    if (omega) omega[i] = w.omega;
    if (up) up[i] = w.up;
    if (down) down[i] = w.down;
  };
  if (!angular) {
    for (int i = 0; i < size; ++i) store(i, disc_weights(false, size, i, j));
    return;
  }
  const RowStrips s = row_strips(size, j);
  const int order = angular_gauss_order(size);
  std::vector<Moments> above(static_cast<std::size_t>(size)), below(above.size());
  if (s.above1 > s.above0) angular_upper_row(size, s.above0, s.above1, order, above.data());
  if (s.below1 > s.below0) angular_upper_row(size, s.below0, s.below1, order, below.data());
  for (int i = 0; i < size; ++i) store(i, combine(above[i], below[i]));
}

bool disc_pixel_valid(int size, int i, int j) { return nearest_r2(disc_rect(size, i, j)) < 1.0; }

}  // namespace probe::layout_detail
