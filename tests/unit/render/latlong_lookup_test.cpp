// The renderer's lat-long lookup (render/latlong_lookup.h): the polynomial atan2 stays within
// its stated error of std::atan2 in every octant, and the lookup gives exactly floor(
// Layout::image_point) for random directions and for directions on and next to pixel edges.
#include "render/latlong_lookup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace probe::render_detail {
namespace {

TEST(LatLongLookup, FastAtan2IsWithinItsErrorBound) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  for (int k = 0; k < 2000000; ++k) {
    const double y = u(rng), x = u(rng);
    worst = std::max(worst, std::abs(fast_atan2(y, x) - std::atan2(y, x)));
  }
  for (int k = 0; k <= 100000; ++k) {  // the octant edges and the axes
    const double t = k / 100000.0;
    for (double y : {t, -t, 1.0, -1.0})
      for (double x : {t, -t, 1.0, -1.0})
        if (x != 0 || y != 0) worst = std::max(worst, std::abs(fast_atan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 6e-9);
  EXPECT_LT(worst * 10, LatLongLookup::kAngleError);
}

TEST(LatLongLookup, IsFloorOfImagePoint) {
  for (int w : {16, 64, 2048, 16384}) {
    const Layout layout(LayoutKind::kLatLong, w, w / 2);
    const LatLongLookup lookup(layout);
    auto check = [&](const Vec3& d) {
      double x, y;
      layout.image_point(d, &x, &y);
      int i, j;
      lookup.pixel(d, &i, &j);
      ASSERT_EQ(i, std::clamp(static_cast<int>(x), 0, w - 1)) << w << " " << d;
      ASSERT_EQ(j, std::clamp(static_cast<int>(y), 0, w / 2 - 1)) << w << " " << d;
    };
    std::mt19937_64 rng(w);
    std::uniform_real_distribution<double> u(0, 1);
    for (int k = 0; k < 300000; ++k) {
      const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
      check(Vec3(r * std::cos(phi), z, r * std::sin(phi)));
    }
    // On and beside the pixel edges, where the polynomial alone could pick the neighbour.
    for (int k = 0; k < 100000; ++k) {
      const double off = (u(rng) - 0.5) * std::ldexp(1.0, -static_cast<int>(20 * u(rng)) - 10);
      const double x = std::floor(u(rng) * w) + (k % 2 ? off : u(rng));
      const double y = std::floor(u(rng) * w / 2) + (k % 2 ? u(rng) : off);
      Vec3 d;
      layout.direction(std::clamp(x, 0.0, 1.0 * w), std::clamp(y, 0.0, 0.5 * w), &d);
      check(d.normalized());
    }
    for (const Vec3& d : {Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(-0.0, 0, 1),
                          Vec3(1, 0, 0), Vec3(-1, 0, 0)})
      check(d);
  }
}

}  // namespace
}  // namespace probe::render_detail
