// Private to libprobe: the per-family pieces behind probe::Layout (layout.h). Each family lives
// in its own file: layout_latlong.cpp, layout_disc.cpp (+ layout_ball.cpp, layout_angular.cpp),
// layout_cube.cpp, layout_equal_area.cpp. All weights are in steradians.
#pragma once

#include "probe/core/layout.h"

#include <vector>

namespace probe::layout_detail {

// Ω, ∫ max(0, d_y) dΩ and ∫ max(0, −d_y) dΩ of one pixel.
struct PixelWeights {
  double omega = 0.0;
  double up = 0.0;
  double down = 0.0;
};

// Ω and ∫ d_y dΩ of a region lying wholly in the upper half (d_y ≥ 0).
struct Moments {
  double omega = 0.0;
  double up = 0.0;
};

// ---- lat-long (layout_latlong.cpp) ----
void latlong_bands(int width, int height, std::vector<double>* omega, std::vector<double>* up,
                   std::vector<double>* down);
bool latlong_direction(int width, int height, double x, double y, Vec3* d);
void latlong_image_point(int width, int height, const Vec3& d, double* x, double* y);

// ---- mirror ball and angular map: the inscribed unit disc (layout_disc.cpp) ----
bool disc_direction(bool angular, int size, double x, double y, Vec3* d);
void disc_image_point(bool angular, int size, const Vec3& d, double* x, double* y);
PixelWeights disc_weights(bool angular, int size, int i, int j);
void disc_row_weights(bool angular, int size, int j, double* omega, double* up, double* down);
bool disc_pixel_valid(int size, int i, int j);

// Moments of R ∩ disc for R = [u0, u1] × [v0, v1] with 0 ≤ v0 ≤ v1 in disc coordinates.
Moments ball_upper_moments(double u0, double u1, double v0, double v1);    // layout_ball.cpp
Moments angular_upper_moments(double u0, double u1, double v0, double v1,  // layout_angular.cpp
                              int gauss_order);
// The same for every pixel i of a row strip [v0, v1] (0 ≤ v0 ≤ v1) of an N-wide disc, pixel i
// spanning u ∈ [(2i − N)/N, (2i + 2 − N)/N]; out holds N values. Bit-identical to the above.
void angular_upper_row(int size, double v0, double v1, int gauss_order, Moments* out);
// Gauss–Legendre order that makes angular edge integrals exact to rounding for this size.
int angular_gauss_order(int size);

// ---- cube layouts (layout_cube.cpp) ----
bool cube_direction(LayoutKind kind, int face, double x, double y, Vec3* d);
void cube_image_point(LayoutKind kind, int face, const Vec3& d, double* x, double* y);
PixelWeights cube_weights(LayoutKind kind, int face, int i, int j);
void cube_row_weights(LayoutKind kind, int face, int j, double* omega, double* up,
                      double* down);
bool cube_pixel_valid(LayoutKind kind, int face, int i, int j);

// ---- equal-area octahedral square (layout_equal_area.cpp) ----
bool equal_area_direction(int size, double x, double y, Vec3* d);
void equal_area_image_point(int size, const Vec3& d, double* x, double* y);
PixelWeights equal_area_weights(int size, int i, int j);
void equal_area_row_weights(int size, int j, double* omega, double* up, double* down);

}  // namespace probe::layout_detail
