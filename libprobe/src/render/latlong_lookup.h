// Private to libprobe: the renderer's nearest-pixel lookup of a lat-long map along a direction,
// on every escaping ray. Layout::image_point's pixel, with its two libm atan2 (a third of the
// renderer's time in them) replaced by a polynomial one, fast_atan2 (error < 6e-9 rad, tested
// against std::atan2); within margin() pixels of a pixel edge, where that error could pick the
// neighbour, Layout::image_point decides, so the pixel is always the one floor(image_point)
// gives.
#pragma once

#include "probe/core/layout.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>

namespace probe::render_detail {

// atan(a) for a in [0, 1]: a · P(a²), P of degree 8, fitted to atan(a)/a by weighted least
// squares on a 2·10^5-point grid of [0, 1] (reweighted towards the largest errors, a minimax
// approximation): max |error| 5.8e-9 rad.
inline double atan01(double a) {
  const double s = a * a;
  return a * (0.9999998863654299 +
              s * (-0.33332596899808087 +
                   s * (0.1998590439742133 +
                        s * (-0.14161210945705793 +
                             s * (0.10498874764250826 +
                                  s * (-0.07234703899465761 +
                                       s * (0.039779382089817794 +
                                            s * (-0.01440020397581776 + s * 0.0024564304889036492))))))));
}

// atan2(y, x) through atan01 (octant reduction); error < 6e-9 rad; the signs of zeros as
// std::atan2's (atan2(−0, −1) = −π).
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  double r = hi > 0 ? atan01(lo / hi) : 0.0;
  if (ay > ax) r = kPi / 2 - r;
  if (x < 0) r = kPi - r;
  return std::signbit(y) ? -r : r;
}

class LatLongLookup {
 public:
  // The bound on fast_atan2's error the margin is built on (17 × the fit's).
  static constexpr double kAngleError = 1e-7;

  explicit LatLongLookup(const Layout& layout)
      : layout_(layout),
        w_(layout.width()),
        h_(layout.height()),
        margin_(kAngleError * std::max(w_, 2 * h_) / (2 * kPi) + 1e-9) {}

  // Pixels: kAngleError in pixels of the map (x: W / 2π per rad, y: H / π), + rounding.
  double margin() const { return margin_; }

  // (i, j) = floor of Layout::image_point(d), clamped to the image; d unit.
  void pixel(const Vec3& d, int* i, int* j) const {
    const double phi = fast_atan2(d.x, -d.z);
    const double e = fast_atan2(d.y, std::sqrt(d.x * d.x + d.z * d.z));
    double x = w_ * (0.5 + phi * (0.5 / kPi)), y = h_ * (0.5 - e * (1 / kPi));
    const double ax = x - std::floor(x), ay = y - std::floor(y);
    if (std::min(ax, 1 - ax) < margin_ || std::min(ay, 1 - ay) < margin_) layout_.image_point(d, &x, &y);
    *i = std::clamp(static_cast<int>(x), 0, w_ - 1);
    *j = std::clamp(static_cast<int>(y), 0, h_ - 1);
  }

 private:
  const Layout& layout_;
  int w_, h_;
  double margin_;
};

}  // namespace probe::render_detail
