#include "probe/core/layout.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include <ImfArray.h>
#include <ImfRgbaFile.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace probe {
namespace {

constexpr std::array<LayoutKind, 7> kAllKinds{LayoutKind::kLatLong,    LayoutKind::kMirrorBall,
                                              LayoutKind::kAngular,    LayoutKind::kCubeVCross,
                                              LayoutKind::kCubeHCross, LayoutKind::kCubeStrip,
                                              LayoutKind::kEqualArea};

std::string describe(const Layout& l) {
  return std::string(layout_name(l.kind())) + " " + std::to_string(l.width()) + "x" +
         std::to_string(l.height());
}

Layout cube(LayoutKind kind, int face) {
  switch (kind) {
    case LayoutKind::kCubeVCross:
      return Layout(kind, 3 * face, 4 * face);
    case LayoutKind::kCubeHCross:
      return Layout(kind, 4 * face, 3 * face);
    default:
      return Layout(kind, face, 6 * face);
  }
}

// Every layout and size of the exactness acceptance test, including odd sizes where the
// horizon cuts through a pixel row.
std::vector<Layout> acceptance_layouts() {
  std::vector<Layout> all;
  for (int h : {1, 2, 3, 32, 500, 501}) all.emplace_back(LayoutKind::kLatLong, 2 * h, h);
  for (int n : {1, 2, 3, 8, 15, 64, 65, 511}) {
    all.emplace_back(LayoutKind::kMirrorBall, n, n);
    all.emplace_back(LayoutKind::kAngular, n, n);
  }
  for (int f : {1, 2, 7, 64, 255}) {
    for (LayoutKind k :
         {LayoutKind::kCubeVCross, LayoutKind::kCubeHCross, LayoutKind::kCubeStrip}) {
      all.push_back(cube(k, f));
    }
  }
  return all;
}

Vec3 random_direction(std::mt19937& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const Vec3 d(g(rng), g(rng), g(rng));
    if (d.length() > 1e-3) return d.normalized();
  }
}

// ---------------------------------------------------------------------------------------------
// Names, detection, sizes

TEST(LayoutNames, RoundTripAndRejectUnknown) {
  for (LayoutKind k : kAllKinds) EXPECT_EQ(parse_layout(layout_name(k)), k);
  try {
    parse_layout("fisheye");
    FAIL() << "parse_layout accepted fisheye";
  } catch (const UsageError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fisheye"), std::string::npos) << what;
    for (LayoutKind k : kAllKinds) {
      EXPECT_NE(what.find(std::string(layout_name(k))), std::string::npos) << what;
    }
  }
  EXPECT_THROW(parse_layout("cube"), UsageError);  // the EXR attribute value, not a CLI name
}

TEST(LayoutDetect, FromSize) {
  const std::optional<std::string> none;
  EXPECT_EQ(detect_layout(1024, 512, none), LayoutKind::kLatLong);
  EXPECT_EQ(detect_layout(2, 1, none), LayoutKind::kLatLong);
  EXPECT_EQ(detect_layout(768, 1024, none), LayoutKind::kCubeVCross);
  EXPECT_EQ(detect_layout(1024, 768, none), LayoutKind::kCubeHCross);
  EXPECT_EQ(detect_layout(256, 1536, none), LayoutKind::kCubeStrip);
  // Square images are mirror balls or angular maps: the caller must ask for --layout.
  EXPECT_EQ(detect_layout(512, 512, none), std::nullopt);
  EXPECT_EQ(detect_layout(1000, 501, none), std::nullopt);
  EXPECT_EQ(detect_layout(769, 1024, none), std::nullopt);
  EXPECT_EQ(detect_layout(256, 1537, none), std::nullopt);
  EXPECT_EQ(detect_layout(0, 0, none), std::nullopt);
}

TEST(LayoutDetect, AttributeWins) {
  EXPECT_EQ(detect_layout(256, 1536, std::string("cube")), LayoutKind::kCubeStrip);
  EXPECT_EQ(detect_layout(1024, 512, std::string("latlong")), LayoutKind::kLatLong);
  EXPECT_EQ(detect_layout(512, 512, std::string("angular")), LayoutKind::kAngular);
  EXPECT_EQ(detect_layout(512, 512, std::string("mirrorball")), LayoutKind::kMirrorBall);
  EXPECT_EQ(detect_layout(768, 1024, std::string("cube-vcross")), LayoutKind::kCubeVCross);
  // A recognised attribute wins even over a contradicting size (the Layout then refuses it).
  EXPECT_EQ(detect_layout(512, 512, std::string("latlong")), LayoutKind::kLatLong);
  // An unknown value is ignored.
  EXPECT_EQ(detect_layout(1024, 512, std::string("octahedral")), LayoutKind::kLatLong);
}

TEST(LayoutSize, WrongSizeThrowsDataErrorNamingTheRule) {
  try {
    Layout(LayoutKind::kLatLong, 512, 512);
    FAIL() << "latlong accepted 512 x 512";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("width = 2 × height"), std::string::npos) << what;
    EXPECT_NE(what.find("512 × 512"), std::string::npos) << what;
    EXPECT_EQ(e.path(), "");
  }
  EXPECT_THROW(Layout(LayoutKind::kMirrorBall, 64, 32), DataError);
  EXPECT_THROW(Layout(LayoutKind::kAngular, 65, 64), DataError);
  EXPECT_THROW(Layout(LayoutKind::kCubeVCross, 100, 133), DataError);
  EXPECT_THROW(Layout(LayoutKind::kCubeVCross, 1024, 768), DataError);
  EXPECT_THROW(Layout(LayoutKind::kCubeHCross, 768, 1024), DataError);
  EXPECT_THROW(Layout(LayoutKind::kCubeStrip, 10, 61), DataError);
  EXPECT_THROW(Layout(LayoutKind::kLatLong, 0, 0), DataError);
  EXPECT_THROW(Layout(LayoutKind::kMirrorBall, -4, -4), DataError);
}

TEST(LayoutSize, DefaultSizesFitTheirLayout) {
  int w = 0, h = 0;
  default_size(LayoutKind::kLatLong, 1024, &w, &h);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 512);
  default_size(LayoutKind::kAngular, 1024, &w, &h);
  EXPECT_EQ(w, 512);
  EXPECT_EQ(h, 512);
  default_size(LayoutKind::kCubeVCross, 1024, &w, &h);
  EXPECT_EQ(w, 768);
  EXPECT_EQ(h, 1024);
  default_size(LayoutKind::kCubeStrip, 1024, &w, &h);
  EXPECT_EQ(w, 256);
  EXPECT_EQ(h, 1536);
  for (LayoutKind k : kAllKinds) {
    for (int lw : {1, 2, 3, 1000, 1023}) {
      default_size(k, lw, &w, &h);
      EXPECT_NO_THROW(Layout(k, w, h)) << layout_name(k) << " from " << lw;
      EXPECT_EQ(detect_layout(w, h, std::string(layout_name(k))), k);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Exactness: a uniform map of value 1

// Sums are accumulated in long double: with up to 10⁶ terms a double sum would itself carry
// errors of 1e-12 relative, hiding what the weights do.
struct Sums {
  long double omega = 0, up = 0, down = 0;
};

TEST(LayoutUniform, SumsArePiPiAndFourPiInEveryLayout) {
  // Why 1e-9: the acceptance criterion. The weights are closed forms or Gauss–Legendre
  // converged to rounding, and reach ~1e-14 (see the report in the commit).
  for (const Layout& l : acceptance_layouts()) {
    SCOPED_TRACE(describe(l));
    Sums pixel, row;
    std::vector<double> o(l.width()), u(l.width()), d(l.width());
    for (int j = 0; j < l.height(); ++j) {
      l.row_weights(j, o.data(), u.data(), d.data());
      for (int i = 0; i < l.width(); ++i) {
        pixel.omega += l.solid_angle(i, j);
        pixel.up += l.up_weight(i, j);
        pixel.down += l.down_weight(i, j);
        row.omega += o[i];
        row.up += u[i];
        row.down += d[i];
      }
    }
    for (const Sums& s : {pixel, row}) {
      EXPECT_NEAR(static_cast<double>(s.omega / (4 * kPi)), 1.0, 1e-9);
      EXPECT_NEAR(static_cast<double>(s.up / kPi), 1.0, 1e-9);
      EXPECT_NEAR(static_cast<double>(s.down / kPi), 1.0, 1e-9);
    }
    EXPECT_NEAR(l.total_solid_angle() / (4 * kPi), 1.0, 1e-9);
  }
}

TEST(LayoutUniform, RowWeightsArePixelWeights) {
  // The fast path must not change a single value (same formulas, same association order).
  for (const Layout& l : {Layout(LayoutKind::kAngular, 33, 33), Layout(LayoutKind::kMirrorBall, 33, 33),
                          cube(LayoutKind::kCubeVCross, 5), cube(LayoutKind::kCubeHCross, 5),
                          cube(LayoutKind::kCubeStrip, 5), Layout(LayoutKind::kLatLong, 66, 33)}) {
    SCOPED_TRACE(describe(l));
    std::vector<double> o(l.width()), u(l.width()), d(l.width());
    for (int j = 0; j < l.height(); ++j) {
      l.row_weights(j, o.data(), u.data(), nullptr);
      l.row_weights(j, nullptr, nullptr, d.data());
      for (int i = 0; i < l.width(); ++i) {
        EXPECT_DOUBLE_EQ(o[i], l.solid_angle(i, j)) << i << "," << j;
        EXPECT_DOUBLE_EQ(u[i], l.up_weight(i, j)) << i << "," << j;
        EXPECT_DOUBLE_EQ(d[i], l.down_weight(i, j)) << i << "," << j;
        EXPECT_EQ(l.valid(i, j), l.solid_angle(i, j) > 0.0) << i << "," << j;
      }
    }
  }
}

TEST(LayoutUniform, MaskedPixels) {
  const Layout ball(LayoutKind::kMirrorBall, 64, 64);
  EXPECT_FALSE(ball.valid(0, 0));
  EXPECT_EQ(ball.solid_angle(0, 63), 0.0);
  EXPECT_TRUE(ball.valid(32, 32));
  EXPECT_TRUE(ball.valid(0, 32));  // the rim reaches the middle of the edge pixel
  const Layout cross = cube(LayoutKind::kCubeVCross, 8);
  EXPECT_FALSE(cross.valid(0, 0));
  EXPECT_EQ(cross.up_weight(23, 31), 0.0);
  EXPECT_TRUE(cross.valid(12, 4));
  Vec3 d;
  EXPECT_FALSE(cross.direction(1.0, 1.0, &d));
  EXPECT_FALSE(ball.direction(0.5, 0.5, &d));
  EXPECT_FALSE(ball.direction(-1.0, 32.0, &d));
  EXPECT_EQ(ball.solid_angle(-1, 3), 0.0);
  EXPECT_EQ(ball.solid_angle(64, 3), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Per-pixel weights against brute force

constexpr double kInward = 1e-11;

struct Brute {
  double omega = 0, up = 0, down = 0;
  double slack = 0;  // bound on what the partly covered leaves at the domain edge may miss
};

// Integrates a pixel by recursive subdivision, independently of the layout's formulas: each
// leaf inside the domain contributes |∂d/∂x × ∂d/∂y| · area at its centre, the Jacobian taken
// by central differences of direction(); leaves cut by the domain edge are refined to
// max_depth and then counted as half full, ± half, with density_bound (sr per pixel²).
class BruteForce {
 public:
  BruteForce(const Layout& l, int i, int j, double density_bound)
      : layout_(l), i_(i), j_(j), density_bound_(density_bound) {}

  Brute run(int min_depth, int max_depth) const {
    Brute b;
    cell(i_, j_, 1.0, 0, min_depth, max_depth, &b);
    return b;
  }

 private:
  // Points on the pixel's right or bottom side are moved kInward px inwards, so that they
  // are looked up in this pixel's cube face, not in the next cell.
  bool dir(double x, double y, Vec3* d) const {
    return layout_.direction(std::min(x, i_ + 1.0 - kInward), std::min(y, j_ + 1.0 - kInward),
                             d);
  }

  // dΩ per pixel² and the direction at (x, y), or false if a difference point leaves the
  // domain.
  bool jacobian(double x, double y, double h, double* density, Vec3* d) const {
    Vec3 xp, xm, yp, ym;
    if (!dir(x, y, d) || !dir(x + h, y, &xp) || !dir(x - h, y, &xm) || !dir(x, y + h, &yp) ||
        !dir(x, y - h, &ym)) {
      return false;
    }
    *density = (xp - xm).cross(yp - ym).length() / (4.0 * h * h);
    return true;
  }

  void cell(double x, double y, double s, int depth, int min_depth, int max_depth,
            Brute* b) const {
    Vec3 c;
    const int valid = dir(x, y, &c) + dir(x + s, y, &c) + dir(x + s, y + s, &c) +
                      dir(x, y + s, &c);
    if (depth >= min_depth && valid == 4) {
      double density;
      Vec3 mid;
      if (jacobian(x + 0.5 * s, y + 0.5 * s, 1e-3 * s, &density, &mid)) {
        const double omega = density * s * s;
        b->omega += omega;
        b->up += omega * std::max(0.0, mid.y);
        b->down += omega * std::max(0.0, -mid.y);
        return;
      }
    }
    if (depth >= min_depth && valid == 0) {
      Vec3 probe_dir;
      const bool touched = dir(x + 0.5 * s, y, &probe_dir) || dir(x + s, y + 0.5 * s, &probe_dir) ||
                           dir(x + 0.5 * s, y + s, &probe_dir) || dir(x, y + 0.5 * s, &probe_dir);
      if (!touched) return;
    }
    if (depth >= max_depth) {
      const double bound = density_bound_ * s * s;
      b->omega += 0.5 * bound;
      b->slack += 0.5 * bound;
      return;
    }
    const double h = 0.5 * s;
    for (int k = 0; k < 4; ++k) {
      cell(x + h * (k % 2), y + h * (k / 2), h, depth + 1, min_depth, max_depth, b);
    }
  }

  const Layout& layout_;
  int i_, j_;
  double density_bound_;
};

// Largest dΩ per image pixel² of a layout (only needed where the domain edge cuts pixels).
double density_bound(const Layout& l) {
  const double n = l.width();
  if (l.kind() == LayoutKind::kMirrorBall) return 4.0 * 4.0 / (n * n);    // dΩ = 4 du dv
  if (l.kind() == LayoutKind::kAngular) return kPi * kPi * 4.0 / (n * n);  // π sin πr / r ≤ π²
  return 0.0;
}

void expect_matches_brute_force(const Layout& l, int i, int j) {
  SCOPED_TRACE(describe(l) + " pixel " + std::to_string(i) + "," + std::to_string(j));
  BruteForce brute(l, i, j, density_bound(l));
  // Leaves of at most 1/8 px, and finer for small images, whose pixels are large angles.
  const int depth =
      3 + std::max(0, static_cast<int>(std::ceil(std::log2(32.0 / std::max(l.width(), l.height())))));
  const Brute coarse = brute.run(depth, depth + 9);
  const Brute fine = brute.run(depth + 1, depth + 9);
  // Why this tolerance: the midpoint leaves converge as O(leaf²), so the error of the finer
  // sum is about a third of the coarse–fine difference (3× that is a safe bound), plus the
  // slack of the edge leaves, plus the rounding of the central differences (1e-9 relative).
  const auto tol = [&](double a, double b) {
    return 3.0 * std::abs(a - b) + fine.slack + 1e-14 + 1e-9 * std::abs(b);
  };
  EXPECT_NEAR(l.solid_angle(i, j), fine.omega, tol(coarse.omega, fine.omega));
  EXPECT_NEAR(l.up_weight(i, j), fine.up, tol(coarse.up, fine.up));
  EXPECT_NEAR(l.down_weight(i, j), fine.down, tol(coarse.down, fine.down));
  // And the tolerance is meaningful: well below the value itself.
  if (fine.omega > 0.0 && fine.slack == 0.0) {
    EXPECT_LT(tol(coarse.omega, fine.omega), 1e-3 * fine.omega);
  }
}

TEST(LayoutPixel, LatLongMatchesBruteForce) {
  std::mt19937 rng(7);
  for (const Layout& l : {Layout(LayoutKind::kLatLong, 64, 32), Layout(LayoutKind::kLatLong, 1002, 501)}) {
    std::uniform_int_distribution<int> col(0, l.width() - 1);
    for (int j : {0, 1, l.height() / 2 - 1, l.height() / 2, l.height() / 2 + 1, l.height() - 1}) {
      expect_matches_brute_force(l, col(rng), j);
    }
  }
}

TEST(LayoutPixel, CubeFacesMatchBruteForce) {
  std::mt19937 rng(11);
  for (LayoutKind k : {LayoutKind::kCubeVCross, LayoutKind::kCubeHCross, LayoutKind::kCubeStrip}) {
    for (int f : {1, 7, 64}) {
      const Layout l = cube(k, f);
      std::uniform_int_distribution<int> x(0, l.width() - 1), y(0, l.height() - 1);
      int tested = 0;
      while (tested < 12) {
        const int i = x(rng), j = y(rng);
        if (!l.valid(i, j)) continue;
        expect_matches_brute_force(l, i, j);
        ++tested;
      }
      // The rows that straddle the horizon on the side faces (odd F).
      if (f % 2 == 1) {
        const int mid = (k == LayoutKind::kCubeStrip ? 0 : f) + f / 2;
        expect_matches_brute_force(l, f / 3, k == LayoutKind::kCubeStrip ? 4 * f + f / 2 : mid);
      }
    }
  }
}

TEST(LayoutPixel, DiscsMatchBruteForceIncludingTheRim) {
  std::mt19937 rng(5);
  for (LayoutKind k : {LayoutKind::kMirrorBall, LayoutKind::kAngular}) {
    for (int n : {1, 8, 64, 65}) {
      const Layout l(k, n, n);
      std::uniform_int_distribution<int> pick(0, n - 1);
      int interior = 0, rim = 0;
      for (int tries = 0; tries < 20000 && (interior < 8 || rim < 8); ++tries) {
        const int i = pick(rng), j = pick(rng);
        Vec3 d;
        const int corners = l.direction(i, j, &d) + l.direction(i + 1, j, &d) +
                            l.direction(i + 1, j + 1, &d) + l.direction(i, j + 1, &d);
        const bool on_rim = corners > 0 && corners < 4;
        if (on_rim ? rim >= 8 : (corners == 0 || interior >= 8)) continue;
        expect_matches_brute_force(l, i, j);
        (on_rim ? rim : interior)++;
      }
      if (n > 1) {
        EXPECT_GE(rim, 8);
      }
    }
    expect_matches_brute_force(Layout(k, 1, 1), 0, 0);
    // Centre pixels of odd sizes straddle the horizon and contain the pole of the map.
    expect_matches_brute_force(Layout(k, 65, 65), 32, 32);
    expect_matches_brute_force(Layout(k, 65, 65), 0, 32);
  }
}

// ---------------------------------------------------------------------------------------------
// Directions: round trips and orientation

TEST(LayoutDirection, RoundTrips) {
  std::mt19937 rng(3);
  std::vector<Layout> layouts = {Layout(LayoutKind::kLatLong, 64, 32),
                                 Layout(LayoutKind::kMirrorBall, 63, 63),
                                 Layout(LayoutKind::kAngular, 64, 64), cube(LayoutKind::kCubeVCross, 9),
                                 cube(LayoutKind::kCubeHCross, 9), cube(LayoutKind::kCubeStrip, 9)};
  for (const Layout& l : layouts) {
    SCOPED_TRACE(describe(l));
    for (int q = 0; q < 20000; ++q) {
      const Vec3 d = random_direction(rng);
      double x, y;
      l.image_point(d * 3.0, &x, &y);  // any length
      ASSERT_GE(x, 0.0);
      ASSERT_LE(x, l.width());
      ASSERT_GE(y, 0.0);
      ASSERT_LE(y, l.height());
      Vec3 back;
      ASSERT_TRUE(l.direction(x, y, &back)) << x << "," << y;
      // Why 1e-9: exact inverses up to rounding, amplified only near the disc rim (asin near 1).
      EXPECT_NEAR((back - d).length(), 0.0, 1e-9) << d;
      EXPECT_NEAR(back.length(), 1.0, 1e-12);
    }
    std::uniform_real_distribution<double> ux(0.0, l.width()), uy(0.0, l.height());
    for (int q = 0; q < 20000; ++q) {
      const double x = ux(rng), y = uy(rng);
      Vec3 d;
      if (!l.direction(x, y, &d)) continue;
      if (d.z > 1.0 - 1e-6) continue;  // the disc rim is the single direction +Z
      double x2, y2;
      l.image_point(d, &x2, &y2);
      // Points on a lat-long seam may come back on the other side.
      if (l.kind() == LayoutKind::kLatLong && std::abs(x2 - x) > l.width() / 2) continue;
      EXPECT_NEAR(x2, x, 1e-7) << x << "," << y;
      EXPECT_NEAR(y2, y, 1e-7) << x << "," << y;
    }
  }
}

Vec3 seen_at(const Layout& l, double x, double y) {
  Vec3 d(0, 0, 0);
  EXPECT_TRUE(l.direction(x, y, &d)) << describe(l) << " at " << x << "," << y;
  return d;
}

void expect_dir(const Vec3& got, const Vec3& want) {
  EXPECT_NEAR((got - want.normalized()).length(), 0.0, 1e-12) << got << " vs " << want;
}

TEST(LayoutOrientation, LatLong) {
  const Layout l(LayoutKind::kLatLong, 360, 180);
  expect_dir(seen_at(l, 180, 90), Vec3(0, 0, -1));   // centre: front
  expect_dir(seen_at(l, 270, 90), Vec3(1, 0, 0));    // φ = +90°: right
  expect_dir(seen_at(l, 90, 90), Vec3(-1, 0, 0));
  expect_dir(seen_at(l, 0, 90), Vec3(0, 0, 1));      // the seam: back
  expect_dir(seen_at(l, 123, 0), Vec3(0, 1, 0));     // top row: zenith
  expect_dir(seen_at(l, 180, 45), Vec3(0, 1, -1));   // e = 45° above the front
  // Pixel centres: column 0 at φ = −180° + ½ px, row 0 at e = 90° − ½ px.
  const Vec3 c = seen_at(l, 0.5, 0.5);
  EXPECT_NEAR(std::asin(c.y) * 180 / kPi, 89.5, 1e-12);
  EXPECT_NEAR(std::atan2(c.x, -c.z) * 180 / kPi, -179.5, 1e-12);
}

TEST(LayoutOrientation, DiscsShowFrontAtCentreRightAtRightUpAtTop) {
  for (LayoutKind k : {LayoutKind::kMirrorBall, LayoutKind::kAngular}) {
    const Layout l(k, 400, 400);
    SCOPED_TRACE(describe(l));
    expect_dir(seen_at(l, 200, 200), Vec3(0, 0, -1));
    // The lat-long point at φ = +90° (+X) is right of centre, +Y above, and +Z on the rim.
    const double r_side = k == LayoutKind::kAngular ? 0.5 : std::sin(kPi / 4);
    double x, y;
    l.image_point(Vec3(1, 0, 0), &x, &y);
    EXPECT_NEAR(x, 200 * (1 + r_side), 1e-9);
    EXPECT_NEAR(y, 200, 1e-9);
    l.image_point(Vec3(0, 1, 0), &x, &y);
    EXPECT_NEAR(x, 200, 1e-9);
    EXPECT_NEAR(y, 200 * (1 - r_side), 1e-9);
    l.image_point(Vec3(0, 0, 1), &x, &y);
    EXPECT_NEAR(std::hypot(x - 200, y - 200), 200, 1e-9);
    expect_dir(seen_at(l, 400, 200), Vec3(0, 0, 1));
  }
}

// Why: pins the handedness against a real photograph. An orthographic camera looking along +Z
// at a mirror ball sees, at image point (u_img right, v_img up), the normal
// n = (−u_img, v_img, −√(1−r²)) (camera right is −X), and the reflected ray i − 2(i·n)n with
// i = +Z. The ball's centre then reflects −Z, as the layout wants, and the layout equals the
// photograph flipped left-right (HDRShop users "de-mirror" ball photos for this reason).
TEST(LayoutOrientation, MirrorBallIsAPhotographFlippedLeftRight) {
  const int n = 200;
  const Layout l(LayoutKind::kMirrorBall, n, n);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int q = 0; q < 1000; ++q) {
    const double u_img = uni(rng), v_img = uni(rng);
    const double r2 = u_img * u_img + v_img * v_img;
    if (r2 >= 1.0) continue;
    const Vec3 normal(-u_img, v_img, -std::sqrt(1.0 - r2));
    const Vec3 incoming(0, 0, 1);
    const Vec3 reflected = incoming - 2.0 * incoming.dot(normal) * normal;
    const double u_layout = -u_img;  // flipped left-right
    expect_dir(seen_at(l, 0.5 * n * (u_layout + 1), 0.5 * n * (1 - v_img)), reflected);
  }
}

TEST(LayoutOrientation, CrossFaces) {
  const int f = 10;
  const Layout v = cube(LayoutKind::kCubeVCross, f);
  expect_dir(seen_at(v, 1.5 * f, 1.5 * f), Vec3(0, 0, -1));  // front
  expect_dir(seen_at(v, 2.5 * f, 1.5 * f), Vec3(1, 0, 0));   // right
  expect_dir(seen_at(v, 0.5 * f, 1.5 * f), Vec3(-1, 0, 0));  // left
  expect_dir(seen_at(v, 1.5 * f, 0.5 * f), Vec3(0, 1, 0));   // up
  expect_dir(seen_at(v, 1.5 * f, 2.5 * f), Vec3(0, -1, 0));  // down
  expect_dir(seen_at(v, 1.5 * f, 3.5 * f), Vec3(0, 0, 1));   // back
  // The back face is upside down: its top edge meets the floor, its bottom edge the sky, and
  // its left side is still to the left (x), as when the cross is folded through the floor.
  expect_dir(seen_at(v, 1.5 * f, 3.0 * f), Vec3(0, -1, 1));
  expect_dir(seen_at(v, 1.5 * f, 4.0 * f), Vec3(0, 1, 1));
  expect_dir(seen_at(v, 1.9 * f, 3.5 * f), Vec3(0.8, 0, 1));
  // The front face: right is +X, up is +Y.
  expect_dir(seen_at(v, 2.0 * f, 1.5 * f), Vec3(1, 0, -1));
  expect_dir(seen_at(v, 1.5 * f, 1.0 * f), Vec3(0, 1, -1));

  const Layout h = cube(LayoutKind::kCubeHCross, f);
  expect_dir(seen_at(h, 1.5 * f, 1.5 * f), Vec3(0, 0, -1));
  expect_dir(seen_at(h, 2.5 * f, 1.5 * f), Vec3(1, 0, 0));
  expect_dir(seen_at(h, 3.5 * f, 1.5 * f), Vec3(0, 0, 1));
  expect_dir(seen_at(h, 3.5 * f, 1.0 * f), Vec3(0, 1, 1));  // back upright
  expect_dir(seen_at(h, 0.5 * f, 1.5 * f), Vec3(-1, 0, 0));
  expect_dir(seen_at(h, 1.5 * f, 0.5 * f), Vec3(0, 1, 0));
  expect_dir(seen_at(h, 1.5 * f, 2.5 * f), Vec3(0, -1, 0));
}

// Every edge between two used cells of a cross is a fold of the cube: the image is
// continuous across it (including the horizontal cross's wrap from its right end to its left).
TEST(LayoutOrientation, CrossesAreContinuousAcrossFolds) {
  const int f = 16;
  const double eps = 1e-7;
  for (LayoutKind k : {LayoutKind::kCubeVCross, LayoutKind::kCubeHCross}) {
    const Layout l = cube(k, f);
    SCOPED_TRACE(describe(l));
    const int cols = l.width() / f, rows = l.height() / f;
    Vec3 a, b;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        for (double t : {0.1, 0.5, 0.9}) {
          const double x = (c + t) * f, y = (r + 1) * f;  // bottom edge of cell (c, r)
          if (r + 1 < rows && l.direction(x, y - eps, &a) && l.direction(x, y + eps, &b)) {
            EXPECT_LT((a - b).length(), 1e-6) << "below cell " << c << "," << r;
          }
          const double x2 = (c + 1) * f, y2 = (r + t) * f;  // right edge of cell (c, r)
          if (c + 1 < cols && l.direction(x2 - eps, y2, &a) && l.direction(x2 + eps, y2, &b)) {
            EXPECT_LT((a - b).length(), 1e-6) << "right of cell " << c << "," << r;
          }
        }
      }
    }
    if (k == LayoutKind::kCubeHCross) {
      l.direction(4.0 * f - eps, 1.5 * f, &a);
      l.direction(eps, 1.5 * f, &b);
      EXPECT_LT((a - b).length(), 1e-6);
    }
  }
}

// No layout is a mirror image of the lat-long: the image's right × down × viewing direction
// has the same sign everywhere (positive: at the lat-long centre, +X × −Y = −Z).
TEST(LayoutOrientation, NoLayoutIsMirrored) {
  std::mt19937 rng(13);
  for (LayoutKind k : kAllKinds) {
    int w = 0, h = 0;
    default_size(k, 256, &w, &h);
    const Layout l(k, w, h);
    SCOPED_TRACE(describe(l));
    std::uniform_real_distribution<double> ux(0.01, w - 0.01), uy(0.01, h - 0.01);
    const double e = 1e-4;
    for (int q = 0, done = 0; q < 100000 && done < 1000; ++q) {
      const double x = ux(rng), y = uy(rng);
      Vec3 d, xp, xm, yp, ym;
      if (!l.direction(x, y, &d) || !l.direction(x + e, y, &xp) || !l.direction(x - e, y, &xm) ||
          !l.direction(x, y + e, &yp) || !l.direction(x, y - e, &ym)) {
        continue;
      }
      if ((xp - xm).length() > 1e-2 || (yp - ym).length() > 1e-2) continue;  // a seam
      if (d.z > 0.999) continue;                                             // disc rim
      EXPECT_GT((xp - xm).cross(yp - ym).dot(d), 0.0) << x << "," << y;
      ++done;
    }
  }
}

// OpenEXR's CubeMap::faceAndPixelPosition and pixelPosition (ImfEnvmap.cpp), restated: which
// strip face (0…5 = +X, −X, +Y, −Y, +Z, −Z of OpenEXR's frame) sees direction e, and where in
// the face, as face coordinates (s right, t down) in [−1, 1]. OpenEXR's pixel index p of a
// face of F pixels is (s + 1)(F − 1)/2; this leaves that convention out.
void openexr_strip_face(const Vec3& e, int* face, double* s, double* t) {
  const double ax = std::abs(e.x), ay = std::abs(e.y), az = std::abs(e.z);
  double px, py;  // OpenEXR's positionInFace, as coordinates in [−1, 1]
  if (ax >= ay && ax >= az) {
    px = e.y / ax;
    py = e.z / ax;
    *face = e.x > 0 ? 0 : 1;
  } else if (ay >= az) {
    px = e.x / ay;
    py = e.z / ay;
    *face = e.y > 0 ? 2 : 3;
  } else {
    px = e.x / az;
    py = e.y / az;
    *face = e.z > 0 ? 4 : 5;
  }
  // pixelPosition: image x / y of the face from positionInFace (min + p or max − p).
  switch (*face) {
    case 0: *s = py;  *t = -px; break;
    case 1: *s = -py; *t = -px; break;
    case 2: *s = px;  *t = -py; break;
    case 3: *s = px;  *t = py;  break;
    case 4: *s = -px; *t = -py; break;
    default: *s = px; *t = -py; break;
  }
}

TEST(LayoutOrientation, StripFollowsOpenExr) {
  const int f = 32;
  const Layout l = cube(LayoutKind::kCubeStrip, f);
  std::mt19937 rng(17);
  for (int q = 0; q < 20000; ++q) {
    const Vec3 d = random_direction(rng);
    const Vec3 e(-d.x, d.y, -d.z);  // OpenEXR's frame: ours turned 180° about +Y
    int face;
    double s, t;
    openexr_strip_face(e, &face, &s, &t);
    double x, y;
    l.image_point(d, &x, &y);
    EXPECT_NEAR(x, 0.5 * f * (s + 1), 1e-9) << d;
    EXPECT_NEAR(y, f * face + 0.5 * f * (t + 1), 1e-9) << d;
  }
  // OpenEXR's lat-long centre looks along its +Z, i.e. our front −Z, and the strip agrees.
  expect_dir(seen_at(l, 0.5 * f, 4.5 * f), Vec3(0, 0, -1));
  expect_dir(seen_at(l, 0.5 * f, 2.5 * f), Vec3(0, 1, 0));
}

// ---------------------------------------------------------------------------------------------
// The real OpenEXR pair: the same parking lot as a lat-long and as a cube strip.

struct Luminance {
  int width = 0, height = 0;
  std::vector<double> y;
  double at(int x, int row) const { return y[static_cast<std::size_t>(row) * width + x]; }
};

Luminance read_luminance(const std::string& path) {
  Imf::RgbaInputFile file(path.c_str());
  const Imath::Box2i dw = file.dataWindow();
  Luminance out;
  out.width = dw.max.x - dw.min.x + 1;
  out.height = dw.max.y - dw.min.y + 1;
  Imf::Array2D<Imf::Rgba> pixels(out.height, out.width);
  file.setFrameBuffer(&pixels[0][0] - dw.min.x - dw.min.y * out.width, 1, out.width);
  file.readPixels(dw.min.y, dw.max.y);
  out.y.resize(static_cast<std::size_t>(out.width) * out.height);
  for (int r = 0; r < out.height; ++r) {
    for (int c = 0; c < out.width; ++c) {
      const Imf::Rgba& p = pixels[r][c];
      out.y[static_cast<std::size_t>(r) * out.width + c] = 0.2126 * p.r + 0.7152 * p.g + 0.0722 * p.b;
    }
  }
  return out;
}

// Bilinear within one strip face at image point (x, y), pixel centres at i + ½.
double sample_strip(const Luminance& img, double x, double y, bool mirror_faces) {
  const int f = img.width;
  const int face = std::min(static_cast<int>(y / f), 5);
  double px = std::clamp(x - 0.5, 0.0, f - 1.0);
  const double py = std::clamp(y - face * f - 0.5, 0.0, f - 1.0);
  if (mirror_faces) px = f - 1.0 - px;
  const int x0 = std::min(static_cast<int>(px), f - 2), y0 = std::min(static_cast<int>(py), f - 2);
  const double fx = px - x0, fy = py - y0;
  const auto g = [&](int c, int r) { return img.at(c, face * f + r); };
  return (1 - fy) * ((1 - fx) * g(x0, y0) + fx * g(x0 + 1, y0)) +
         fy * ((1 - fx) * g(x0, y0 + 1) + fx * g(x0 + 1, y0 + 1));
}

TEST(LayoutRealFiles, KernerCubeStripAgreesWithKernerLatLong) {
  const std::filesystem::path dir = std::filesystem::path(PROBE_SHARED_DIR) / "probes";
  const auto ll_path = dir / "openexr-images_KernerEnvLatLong.exr";
  const auto cube_path = dir / "openexr-images_KernerEnvCube.exr";
  if (!std::filesystem::exists(ll_path) || !std::filesystem::exists(cube_path)) {
    GTEST_SKIP() << "Kerner probes not found in " << dir;
  }
  const Luminance ll = read_luminance(ll_path.string());
  const Luminance cu = read_luminance(cube_path.string());
  ASSERT_EQ(detect_layout(ll.width, ll.height, std::nullopt), LayoutKind::kLatLong);
  ASSERT_EQ(detect_layout(cu.width, cu.height, std::string("cube")), LayoutKind::kCubeStrip);
  const Layout lat(LayoutKind::kLatLong, ll.width, ll.height);
  const Layout strip(LayoutKind::kCubeStrip, cu.width, cu.height);
  const auto mean_log_difference = [&](bool mirror_faces) {
    double sum = 0.0;
    long count = 0;
    for (int j = 0; j < ll.height; ++j) {
      for (int i = 0; i < ll.width; ++i) {
        Vec3 d;
        lat.direction(i + 0.5, j + 0.5, &d);
        double x, y;
        strip.image_point(d, &x, &y);
        const double a = ll.at(i, j), b = sample_strip(cu, x, y, mirror_faces);
        if (a <= 0.0 || b <= 0.0) continue;
        sum += std::abs(std::log(a / b));
        ++count;
      }
    }
    return sum / count;
  };
  // Why these numbers: the files were resampled separately (and with OpenEXR's pixel centres
  // on the face edges, see layout_cube.cpp); read with our layouts they agree to 4.7 % mean
  // |Δ ln Y| (3.9 % with OpenEXR's centres), while mirrored faces disagree by 54 %.
  EXPECT_LT(mean_log_difference(false), 0.06);
  EXPECT_GT(mean_log_difference(true), 0.3);
}

// ---------------------------------------------------------------------------------------------
// Analytic skies rendered into every layout at about 512-equivalent resolution

double overcast(const Vec3& d) { return d.y > 0 ? (1.0 + 2.0 * d.y) / 3.0 : 0.0; }

double patterned(const Vec3& d) {
  // L = 1 + 2 sin e + sin² e cos φ above the horizon; 0.3 below.
  if (d.y <= 0) return 0.3;
  const double rho = std::hypot(d.x, d.z);
  const double cos_phi = rho > 0 ? -d.z / rho : 1.0;
  return 1.0 + 2.0 * d.y + d.y * d.y * cos_phi;
}

struct Illuminance {
  long double up = 0, down = 0, omega = 0;
};

Illuminance render(const Layout& l, double (*sky)(const Vec3&)) {
  Illuminance e;
  std::vector<double> o(l.width()), u(l.width()), dn(l.width());
  for (int j = 0; j < l.height(); ++j) {
    l.row_weights(j, o.data(), u.data(), dn.data());
    for (int i = 0; i < l.width(); ++i) {
      if (o[i] <= 0.0) continue;
      Vec3 d;
      // A masked pixel centre may still hold a sliver of the domain: take its nearest point.
      if (!l.direction(i + 0.5, j + 0.5, &d)) {
        const double c = 0.5 * l.width();
        const double r = std::hypot(i + 0.5 - c, j + 0.5 - c);
        l.direction(c + (i + 0.5 - c) * (c / r) * (1 - 1e-12),
                    c + (j + 0.5 - c) * (c / r) * (1 - 1e-12), &d);
      }
      const double value = sky(d);
      e.up += value * u[i];
      e.down += value * dn[i];
      e.omega += value * o[i];
    }
  }
  return e;
}

TEST(LayoutSky, AnalyticSkiesGiveTheirHorizontalIlluminance) {
  for (LayoutKind k : kAllKinds) {
    int w = 0, h = 0;
    default_size(k, 1024, &w, &h);
    const Layout l(k, w, h);
    SCOPED_TRACE(describe(l));
    // CIE overcast with L_z = 1: E_h = 2π ∫ (1 + 2 sin e)/3 · sin e cos e de = 7π/9.
    const Illuminance a = render(l, overcast);
    // L = 1 + 2 sin e + sin² e cos φ: the cos φ term integrates to 0, E_h = 2π (½ + ⅔) = 7π/3;
    // the ground of 0.3 gives E_down = 0.3 π.
    const Illuminance b = render(l, patterned);
    // Why 1e-3: the required accuracy. Evaluating L at pixel centres is a midpoint rule, so
    // the error is O(pixel²), ~1e-5 here; the horizon (where L jumps) costs most.
    EXPECT_NEAR(static_cast<double>(a.up) / (7 * kPi / 9), 1.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(b.up) / (7 * kPi / 3), 1.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(b.down) / (0.3 * kPi), 1.0, 1e-3);
    EXPECT_EQ(static_cast<double>(a.down), 0.0);
  }
}

// docs/formulas.md §9.3 tabulates the overcast error of exact band weights with L at
// pixel centres: a regression check that our lat-long bands are exactly those.
TEST(LayoutSky, LatLongReproducesTheReferenceTable) {
  struct Row {
    int width, height;
    double overcast_error;
  };
  // 1002 × 501 stands in for the table's 1000 × 501 (not 2:1), whose −5.1e-6 it matches.
  for (const Row& r : {Row{64, 32, -2.3e-4}, Row{256, 128, -1.4e-5}, Row{1024, 512, -9.0e-7},
                       Row{1002, 501, -5.1e-6}}) {
    const Layout l(LayoutKind::kLatLong, r.width, r.height);
    const double error = static_cast<double>(render(l, overcast).up) / (7 * kPi / 9) - 1.0;
    // The table gives two significant digits.
    EXPECT_NEAR(error, r.overcast_error, 0.06 * std::abs(r.overcast_error)) << describe(l);
  }
}

}  // namespace
}  // namespace probe
