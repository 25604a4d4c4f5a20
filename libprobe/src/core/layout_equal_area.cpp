// Equal-area octahedral square (equal-area): Clarberg's map, as pbrt-v4 reads it for its
// infinite lights. N × N pixels, every pixel exactly 4π/N² sr.
//
// Why this map: Clarberg, "Fast Equal-Area Mapping of the (Hemi)Sphere using SIMD", Journal of
// Graphics Tools 13(3), 2008, in the form of pbrt-v4 (Pharr, Jakob, Humphreys, "Physically Based
// Rendering", 4th ed., §3.8.3, EqualAreaSquareToSphere / EqualAreaSphereToSquare). With
// (u, v) = (2x/N − 1, 2y/N − 1) ∈ [−1, 1]² (y down the image, as pbrt indexes image rows) and
// s = |u| + |v|, its frame (x', y', z') has
//   r = 1 − |1 − s|,  z' = sign(1 − s)(1 − r²),  φ' = (π/4)((|v| − |u|)/r + 1) in the quadrant
//   of (u, v),  (x', y') = r √(2 − r²) (cos φ', sin φ').
// The inner diamond s < 1 is z' > 0; the area element is dΩ = π du dv, hence 4π/N² a pixel.
//
// Our world from pbrt's map frame: (X, Y, Z) = (y', z', x'), a rotation (determinant +1). Why
// this one: the zenith (+Y) is the square's centre (z' up, as in pbrt's own scenes' maps), and the
// image is not mirrored seen from inside, like every other layout of ours. pbrt's coordinate
// system is left-handed (Physically Based Rendering, "Coordinate Systems"), so `imgtool
// makeequiarea` of our lat-long map (pbrt's lat-long: u = φ'/2π, φ' = atan2(y', x'), v = θ'/π)
// is this map's mirror image: convert with probe-convert, and let probe-export write the
// transform.
#include "core/layout_internal.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>

namespace probe::layout_detail {

namespace {

// pbrt's map frame (x', y', z') from our world direction, and back.
Vec3 to_map_frame(const Vec3& d) { return Vec3(d.z, d.x, d.y); }
Vec3 from_map_frame(const Vec3& p) { return Vec3(p.y, p.z, p.x); }

// G with G'' = f for f(s) = max(0, 1 − s²) on s ∈ [0, 1], 0 beyond (the upper hemisphere's
// z' = 1 − s²), and for f(s) = (1 − (2 − s)²) beyond s = 1 (the lower one's −z'). Both f are
// continuous at s = 1, so ∫∫ f(a + b) da db over [a0, a1] × [b0, b1] is
// G(a1 + b1) − G(a0 + b1) − G(a1 + b0) + G(a0 + b0) exactly.
double g_up(double s) {
  if (s <= 1.0) return s * s / 2.0 - s * s * s * s / 12.0;
  return 5.0 / 12.0 + 2.0 / 3.0 * (s - 1.0);
}
double g_down(double s) {
  const double t = s - 1.0;
  if (t <= 0.0) return 0.0;
  return t * t * t / 3.0 - t * t * t * t / 12.0;
}

template <class G>
double rect_integral(G g, double a0, double a1, double b0, double b1) {
  return g(a1 + b1) - g(a0 + b1) - g(a1 + b0) + g(a0 + b0);
}

// ∫∫ over [u0, u1] × [v0, v1] of max(0, ±z') du dv, split at u = 0 and v = 0 so that each part
// lies in one quadrant, where z' depends on |u| + |v| alone.
void cell_moments(double u0, double u1, double v0, double v1, double* up, double* down) {
  *up = 0.0;
  *down = 0.0;
  const double us[2][2] = {{u0, std::min(u1, 0.0)}, {std::max(u0, 0.0), u1}};
  const double vs[2][2] = {{v0, std::min(v1, 0.0)}, {std::max(v0, 0.0), v1}};
  for (const auto& ur : us) {
    if (!(ur[1] > ur[0])) continue;
    const double a0 = std::min(std::abs(ur[0]), std::abs(ur[1]));
    const double a1 = std::max(std::abs(ur[0]), std::abs(ur[1]));
    for (const auto& vr : vs) {
      if (!(vr[1] > vr[0])) continue;
      const double b0 = std::min(std::abs(vr[0]), std::abs(vr[1]));
      const double b1 = std::max(std::abs(vr[0]), std::abs(vr[1]));
      *up += rect_integral(g_up, a0, a1, b0, b1);
      *down += rect_integral(g_down, a0, a1, b0, b1);
    }
  }
}

}  // namespace

bool equal_area_direction(int size, double x, double y, Vec3* d) {
  const double u = 2.0 * x / size - 1.0, v = 2.0 * y / size - 1.0;
  const double au = std::abs(u), av = std::abs(v);
  const double signed_distance = 1.0 - (au + av);
  const double r = 1.0 - std::abs(signed_distance);
  const double phi = (r == 0.0 ? 1.0 : (av - au) / r + 1.0) * kPi / 4.0;
  const double z = std::copysign(1.0 - r * r, signed_distance);
  const double planar = r * std::sqrt(std::max(0.0, 2.0 - r * r));
  const Vec3 p(std::copysign(std::cos(phi), u) * planar, std::copysign(std::sin(phi), v) * planar,
               z);
  *d = from_map_frame(p).normalized();
  return true;
}

void equal_area_image_point(int size, const Vec3& d, double* x, double* y) {
  const Vec3 p = to_map_frame(d.normalized());
  const double ax = std::abs(p.x), ay = std::abs(p.y), az = std::abs(p.z);
  const double r = std::sqrt(std::max(0.0, 1.0 - az));
  const double a = std::max(ax, ay), b = std::min(ax, ay);
  // Why exact atan: pbrt-v4 uses a degree-6 polynomial for 2/π atan(b / a) (max error ~1e-6 of a
  // quadrant); we invert our own forward map exactly.
  double phi = a == 0.0 ? 0.0 : std::atan(b / a) * 2.0 / kPi;
  if (ax < ay) phi = 1.0 - phi;
  double v = phi * r;
  double u = r - v;
  if (p.z < 0.0) {
    std::swap(u, v);
    u = 1.0 - u;
    v = 1.0 - v;
  }
  u = std::copysign(u, p.x);
  v = std::copysign(v, p.y);
  *x = std::clamp(0.5 * (u + 1.0) * size, 0.0, static_cast<double>(size));
  *y = std::clamp(0.5 * (v + 1.0) * size, 0.0, static_cast<double>(size));
}

PixelWeights equal_area_weights(int size, int i, int j) {
  PixelWeights w;
  // Why π du dv: the map is equal-area and its square of area 4 covers 4π sr.
  w.omega = 4.0 * kPi / (static_cast<double>(size) * size);
  const double u0 = 2.0 * i / size - 1.0, u1 = 2.0 * (i + 1) / size - 1.0;
  const double v0 = 2.0 * j / size - 1.0, v1 = 2.0 * (j + 1) / size - 1.0;
  double up = 0.0, down = 0.0;
  cell_moments(u0, u1, v0, v1, &up, &down);
  // Why: z' is our d_y, and dΩ = π du dv.
  w.up = kPi * up;
  w.down = kPi * down;
  return w;
}

void equal_area_row_weights(int size, int j, double* omega, double* up, double* down) {
  for (int i = 0; i < size; ++i) {
    const PixelWeights w = equal_area_weights(size, i, j);
    if (omega) omega[i] = w.omega;
    if (up) up[i] = w.up;
    if (down) down[i] = w.down;
  }
}

}  // namespace probe::layout_detail
