// The equal-area octahedral square against pbrt-v4's published formulas, restated here
// independently of libprobe, and its resampling.
#include "probe/core/layout.h"
#include "probe/core/math.h"
#include "probe/core/resample.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace probe {
namespace {

// pbrt-v4's EqualAreaSquareToSphere (Physically Based Rendering, 4th ed., §3.8.3), p ∈ [0, 1]².
Vec3 pbrt_square_to_sphere(double px, double py) {
  const double u = 2 * px - 1, v = 2 * py - 1;
  const double up = std::abs(u), vp = std::abs(v);
  const double signed_distance = 1 - (up + vp);
  const double d = std::abs(signed_distance);
  const double r = 1 - d;
  const double phi = (r == 0 ? 1 : (vp - up) / r + 1) * kPi / 4;
  const double z = std::copysign(1 - r * r, signed_distance);
  const double cos_phi = std::copysign(std::cos(phi), u);
  const double sin_phi = std::copysign(std::sin(phi), v);
  const double s = r * std::sqrt(std::max(0.0, 2 - r * r));
  return Vec3(cos_phi * s, sin_phi * s, z);
}

// pbrt-v4's EqualAreaSphereToSquare, with its degree-6 minimax polynomial for 2/π atan(b).
void pbrt_sphere_to_square(const Vec3& d, double* px, double* py) {
  const double x = std::abs(d.x), y = std::abs(d.y), z = std::abs(d.z);
  const double r = std::sqrt(std::max(0.0, 1 - z));
  const double a = std::max(x, y);
  double b = std::min(x, y);
  b = a == 0 ? 0 : b / a;
  const double t[7] = {0.406758566246788489601959989e-5, 0.636226545274016134946890922156,
                       0.61572017898280213493197203466e-2, -0.247333733281268944196501420480,
                       0.881770664775316294736387951347e-1, 0.419038818029165735901852432784e-1,
                       -0.251390972343483509333252996350e-1};
  double phi = t[6];
  for (int k = 5; k >= 0; --k) phi = phi * b + t[k];
  if (x < y) phi = 1 - phi;
  double v = phi * r;
  double u = r - v;
  if (d.z < 0) {
    std::swap(u, v);
    u = 1 - u;
    v = 1 - v;
  }
  u = std::copysign(u, d.x);
  v = std::copysign(v, d.y);
  *px = 0.5 * (u + 1);
  *py = 0.5 * (v + 1);
}

// The frame mapping layout.h documents: pbrt's map frame (x', y', z') is our (Z, X, Y).
Vec3 ours_from_pbrt(const Vec3& p) { return Vec3(p.y, p.z, p.x); }
Vec3 pbrt_from_ours(const Vec3& d) { return Vec3(d.z, d.x, d.y); }

TEST(LayoutEqualArea, NameSizeAndDetection) {
  EXPECT_EQ(parse_layout("equal-area"), LayoutKind::kEqualArea);
  EXPECT_EQ(layout_name(LayoutKind::kEqualArea), "equal-area");
  EXPECT_EQ(detect_layout(64, 64, std::string("equal-area")), LayoutKind::kEqualArea);
  EXPECT_EQ(detect_layout(64, 64, std::nullopt), std::nullopt);  // a ball, an angular map or this
  int w = 0, h = 0;
  default_size(LayoutKind::kEqualArea, 2048, &w, &h);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 1024);
  EXPECT_NO_THROW(Layout(LayoutKind::kEqualArea, 7, 7));
}

TEST(LayoutEqualArea, DirectionsArePbrtsInOurFrame) {
  for (int n : {1, 7, 64}) {
    const Layout l(LayoutKind::kEqualArea, n, n);
    for (int j = 0; j <= 4 * n; ++j)
      for (int i = 0; i <= 4 * n; ++i) {
        const double x = i / 4.0, y = j / 4.0;  // centres, edges and corners of pixels
        Vec3 d;
        ASSERT_TRUE(l.direction(x, y, &d));
        const Vec3 want = ours_from_pbrt(pbrt_square_to_sphere(x / n, y / n));
        // Rounding of sin/cos/sqrt: a few ulps.
        EXPECT_LT((d - want).length(), 1e-14) << n << " " << x << "," << y;
      }
  }
}

TEST(LayoutEqualArea, ImagePointsArePbrtsToItsPolynomial) {
  const int n = 256;
  const Layout l(LayoutKind::kEqualArea, n, n);
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  double worst_pbrt = 0.0, worst_round_trip = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
    double x, y, px, py;
    l.image_point(d, &x, &y);
    pbrt_sphere_to_square(pbrt_from_ours(d), &px, &py);
    worst_pbrt = std::max(worst_pbrt, std::hypot(x - px * n, y - py * n));
    Vec3 back;
    ASSERT_TRUE(l.direction(x, y, &back));
    worst_round_trip = std::max(worst_round_trip, (back - d).length());
  }
  std::printf("  [measure] image point vs pbrt-v4's polynomial: %.3g px; round trip %.3g\n",
              worst_pbrt, worst_round_trip);
  // pbrt's polynomial approximates 2/π atan to ~6e-6 (measured here: 5.7e-6 of the half-square),
  // so up to ~n/2 · 1e-5 px.
  EXPECT_LT(worst_pbrt, 0.5 * n * 1e-5);
  // Our inverse is exact: rounding only.
  EXPECT_LT(worst_round_trip, 1e-12);
}

TEST(LayoutEqualArea, OrientationZenithAtCentreNotMirrored) {
  const int n = 64;
  const Layout l(LayoutKind::kEqualArea, n, n);
  Vec3 d;
  l.direction(n / 2.0, n / 2.0, &d);
  EXPECT_LT((d - Vec3(0, 1, 0)).length(), 1e-12);  // centre: zenith
  l.direction(0, 0, &d);
  EXPECT_LT((d - Vec3(0, -1, 0)).length(), 1e-12);  // corners: nadir
  l.direction(n, n / 2.0, &d);
  EXPECT_LT((d - Vec3(0, 0, 1)).length(), 1e-12);  // right vertex of the diamond: x' = +Z
  l.direction(n / 2.0, n, &d);
  EXPECT_LT((d - Vec3(1, 0, 0)).length(), 1e-12);  // bottom vertex: y' = +X
  // Seen from inside, image right × image down · d > 0, as for every other layout.
  const double e = 1e-4, x = 20.3, y = 25.1;
  Vec3 xp, xm, yp, ym;
  l.direction(x, y, &d);
  l.direction(x + e, y, &xp);
  l.direction(x - e, y, &xm);
  l.direction(x, y + e, &yp);
  l.direction(x, y - e, &ym);
  EXPECT_GT((xp - xm).cross(yp - ym).dot(d), 0.0);
}

// ∫ over pixel (i, j) of f(d) dΩ by an m × m midpoint rule on the map's own Jacobian
// |∂d/∂x × ∂d/∂y| (central differences): no use of the equal-area property.
template <class F>
double brute_force(const Layout& l, int i, int j, int m, F f) {
  double sum = 0.0;
  const double h = 1.0 / m, e = 1e-6;
  for (int b = 0; b < m; ++b)
    for (int a = 0; a < m; ++a) {
      const double x = i + (a + 0.5) * h, y = j + (b + 0.5) * h;
      Vec3 d, xp, xm, yp, ym;
      l.direction(x, y, &d);
      l.direction(x + e, y, &xp);
      l.direction(x - e, y, &xm);
      l.direction(x, y + e, &yp);
      l.direction(x, y - e, &ym);
      const double jac = ((xp - xm) / (2 * e)).cross((yp - ym) / (2 * e)).length();
      sum += f(d) * jac * h * h;
    }
  return sum;
}

TEST(LayoutEqualArea, WeightsAreExact) {
  for (int n : {1, 2, 3, 16, 63}) {
    const Layout l(LayoutKind::kEqualArea, n, n);
    double omega = 0.0, up = 0.0, down = 0.0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(l.solid_angle(i, j), 4 * kPi / (n * n));
        omega += l.solid_angle(i, j);
        up += l.up_weight(i, j);
        down += l.down_weight(i, j);
      }
    // ∫ dΩ = 4π, ∫ max(0, ±d_y) dΩ = π over the sphere; rounding of n² terms.
    EXPECT_NEAR(omega, 4 * kPi, 1e-12) << n;
    EXPECT_NEAR(up, kPi, 1e-12) << n;
    EXPECT_NEAR(down, kPi, 1e-12) << n;
  }
  const Layout l(LayoutKind::kEqualArea, 15, 15);
  std::vector<double> row_omega(15), row_up(15), row_down(15);
  for (int j : {0, 3, 7, 11}) {
    l.row_weights(j, row_omega.data(), row_up.data(), row_down.data());
    for (int i = 0; i < 15; ++i) {
      EXPECT_EQ(row_up[i], l.up_weight(i, j));
      EXPECT_EQ(row_down[i], l.down_weight(i, j));
      // A 200 × 200 midpoint rule over a pixel the horizon (a kink of max(0, d_y)) may cross:
      // error ~1/200 of the crossing band, below 1e-4 of the pixel's 4π/225 sr.
      const double omega = brute_force(l, i, j, 200, [](const Vec3&) { return 1.0; });
      const double up = brute_force(l, i, j, 200, [](const Vec3& d) { return std::max(0.0, d.y); });
      const double down =
          brute_force(l, i, j, 200, [](const Vec3& d) { return std::max(0.0, -d.y); });
      const double tol = 1e-4 * l.solid_angle(i, j);
      EXPECT_NEAR(row_omega[i], omega, tol) << i << "," << j;
      EXPECT_NEAR(row_up[i], up, tol) << i << "," << j;
      EXPECT_NEAR(row_down[i], down, tol) << i << "," << j;
    }
  }
}

// ---- resampling ----

Vec3 from_angles(double az_deg, double el_deg) {
  const double a = az_deg * kPi / 180, e = el_deg * kPi / 180;
  return Vec3(std::sin(a) * std::cos(e), std::sin(e), -std::cos(a) * std::cos(e));
}

double energy(const Image& img, const Layout& l, int c, const Vec3* centre, double cone_deg) {
  double sum = 0.0;
  const double cos_cone = std::cos(cone_deg * kPi / 180);
  for (int j = 0; j < l.height(); ++j)
    for (int i = 0; i < l.width(); ++i) {
      Vec3 d;
      if (!l.pixel_direction(i, j, &d)) continue;
      if (centre && d.dot(*centre) < cos_cone) continue;
      sum += img.at(c, i, j) * l.solid_angle(i, j);
    }
  return sum;
}

double horizontal(const Image& img, const Layout& l, int c) {
  double sum = 0.0;
  for (int j = 0; j < l.height(); ++j)
    for (int i = 0; i < l.width(); ++i) sum += img.at(c, i, j) * l.up_weight(i, j);
  return sum;
}

TEST(LayoutEqualArea, LatLongRoundTripKeepsSunsAndIlluminance) {
  const Layout ll(LayoutKind::kLatLong, 1024, 512), ea(LayoutKind::kEqualArea, 512, 512);
  Image in(ll.width(), ll.height());
  // Channel 0: an overcast sky (CIE 1 + 2 sin e, its shape) over a ground of its horizon's
  // luminance, and one-pixel suns; 1: the sky alone; 2: a sky brightening towards one side.
  // Why a continuous ground: a jump at the horizon, where the square folds, would measure the
  // slope limiter's non-linearity (channel 0 minus channel 1), not the layout.
  const Vec3 side = from_angles(40.0, 10.0);
  for (int j = 0; j < ll.height(); ++j)
    for (int i = 0; i < ll.width(); ++i) {
      Vec3 d;
      ll.pixel_direction(i, j, &d);
      const double sky = 1 + 2 * std::max(0.0, d.y);
      in.at(0, i, j) = static_cast<float>(sky);
      in.at(1, i, j) = static_cast<float>(sky);
      in.at(2, i, j) = static_cast<float>(1.0 + std::exp(3.0 * (d.dot(side) - 1.0)) * 5.0);
    }
  // The last two lie on the horizon, where the square folds (its diamond's edges).
  const std::vector<Vec3> suns{from_angles(23.7, 37.3), from_angles(-120.0, 5.0),
                               from_angles(88.0, 89.0),  from_angles(170.0, -30.0),
                               from_angles(0.0, 89.9),   from_angles(45.0, 0.0),
                               from_angles(-135.0, 0.0)};
  const std::size_t on_fold = 5;
  // Why 2 % of the sky's energy each: small enough that the global renormalisation cannot hide
  // a local loss.
  const double e_sun = 0.02 * energy(in, ll, 1, nullptr, 0);
  for (const Vec3& s : suns) {
    double x, y;
    ll.image_point(s, &x, &y);
    const int i = std::min(static_cast<int>(x), ll.width() - 1);
    const int j = std::min(static_cast<int>(y), ll.height() - 1);
    in.at(0, i, j) += static_cast<float>(e_sun / ll.solid_angle(i, j));
  }
  const Image mid = resample(in, ll, ea);
  const Image back = resample(mid, ea, ll);
  double worst_sun = 0.0, worst_mid = 0.0, worst_fold = 0.0;
  for (std::size_t k = 0; k < suns.size(); ++k) {
    const Vec3& s = suns[k];
    const double cone = 3 * 360.0 / 512;  // 3 widths of the coarser (equal-area) pixel
    const double want = energy(in, ll, 0, &s, cone) - energy(in, ll, 1, &s, cone);
    const double got = energy(back, ll, 0, &s, cone) - energy(back, ll, 1, &s, cone);
    const double got_mid = energy(mid, ea, 0, &s, cone) - energy(mid, ea, 1, &s, cone);
    const double err = std::max(std::abs(got - want), std::abs(got_mid - want)) / want;
    if (k >= on_fold) {
      worst_fold = std::max(worst_fold, err);
      continue;
    }
    worst_sun = std::max(worst_sun, std::abs(got - want) / want);
    worst_mid = std::max(worst_mid, std::abs(got_mid - want) / want);
  }
  double worst_e = 0.0, worst_total = 0.0;
  for (int c = 0; c < 3; ++c) {
    worst_e = std::max(worst_e, std::abs(horizontal(back, ll, c) / horizontal(in, ll, c) - 1));
    worst_total = std::max(worst_total, std::abs(energy(mid, ea, c, nullptr, 0) /
                                                  energy(in, ll, c, nullptr, 0) - 1));
  }
  std::printf("  [measure] latlong->equal-area->latlong: sun %.3g (in equal-area %.3g), on the "
              "fold %.3g, E_h %.3g, total %.3g\n",
              worst_sun, worst_mid, worst_fold, worst_e, worst_total);
  // The acceptance criterion for the equal-area map: energy kept to 0.1 %, locally for each sun.
  EXPECT_LT(worst_sun, 1e-3);
  EXPECT_LT(worst_mid, 1e-3);
  // On the fold, measured 1.2e-3: within the 0.5 % every other layout's round trip is held to.
  EXPECT_LT(worst_fold, 5e-3);
  EXPECT_LT(worst_e, 1e-3);
  EXPECT_LT(worst_total, 1e-6);  // renormalised globally: rounding
}

}  // namespace
}  // namespace probe
