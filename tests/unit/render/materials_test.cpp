// The renderer's private sampling helpers (render/materials.h): sincos_2pi agrees with libm to
// double rounding, frame() is orthonormal and right-handed for every normal (the poles
// included), and cosine_direction() is cosine-distributed (E[n·d] = 2/3, E[(n·d)²] = 1/2).
#include "render/materials.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace probe::render_detail {
namespace {

TEST(Materials, Sincos2PiMatchesLibm) {
  double worst = 0;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 1000000; ++k) {
    const double v = k < 4096 ? k / 4096.0 : u(rng);
    double s, c;
    sincos_2pi(v, &s, &c);
    worst = std::max({worst, std::abs(s - std::sin(2 * kPi * v)), std::abs(c - std::cos(2 * kPi * v))});
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(Materials, FrameIsOrthonormal) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> ns{Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1e-9, 0, -1).normalized(), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  for (int k = 0; k < 100000; ++k) {
    const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
    ns.push_back(Vec3(r * std::cos(phi), r * std::sin(phi), z));
  }
  for (const Vec3& n : ns) {
    Vec3 t, b;
    frame(n, &t, &b);
    EXPECT_NEAR(t.length(), 1, 1e-12);
    EXPECT_NEAR(b.length(), 1, 1e-12);
    EXPECT_NEAR(t.dot(b), 0, 1e-12);
    EXPECT_NEAR(t.dot(n), 0, 1e-12);
    EXPECT_NEAR(b.dot(n), 0, 1e-12);
    EXPECT_NEAR((t.cross(b) - n).length(), 0, 1e-12);
  }
}

TEST(Materials, CosineDirectionIsCosineDistributed) {
  const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  const int count = 400000;
  double m1 = 0, m2 = 0, mx = 0;
  Vec3 t, b;
  frame(n, &t, &b);
  for (int k = 0; k < count; ++k) {
    const double u1 = u(rng);
    const Vec3 d = cosine_direction(n, u1, u(rng));
    ASSERT_NEAR(d.length(), 1, 1e-12);
    ASSERT_NEAR(d.dot(n), std::sqrt(1 - u1), 1e-12);
    m1 += d.dot(n);
    m2 += d.dot(n) * d.dot(n);
    mx += d.dot(t);
  }
  // E[cos] = 2/3 (sd 0.236), E[cos²] = 1/2 (sd 0.289), E[d·t] = 0 (sd 0.5): 5 standard errors.
  EXPECT_NEAR(m1 / count, 2.0 / 3, 5 * 0.236 / std::sqrt(count));
  EXPECT_NEAR(m2 / count, 0.5, 5 * 0.289 / std::sqrt(count));
  EXPECT_NEAR(mx / count, 0, 5 * 0.5 / std::sqrt(count));
}

}  // namespace
}  // namespace probe::render_detail
