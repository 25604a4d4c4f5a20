#include "probe/core/resample.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "probe/photometry/lights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

namespace probe {
namespace {

using Sky = std::function<double(const Vec3&)>;

double azimuth_deg(const Vec3& d) { return std::atan2(d.x, -d.z) / kDeg; }
double elevation_deg(const Vec3& d) { return std::asin(d.y / d.length()) / kDeg; }

// CIE overcast (Moon–Spencer, 1 + 2 sin e, unnormalised) above the horizon, continuous with a
// uniform ground below.
double overcast(const Vec3& d) { return 1.0 + 2.0 * std::max(d.y, 0.0); }

// CIE 1973 clear sky (Kittler 1967; = CIE S 011 type 12, docs/formulas.md §2), unnormalised: the
// indicatrix's circumsolar peak times the gradation; uniform ground.
Sky clear_sky(const Vec3& sun) {
  return [sun](const Vec3& d) {
    if (d.y <= 0.0) return 1.0;
    const double gamma = std::acos(std::clamp(d.dot(sun), -1.0, 1.0));
    const double c = std::cos(gamma);
    return (0.91 + 10.0 * std::exp(-3.0 * gamma) + 0.45 * c * c) * (1.0 - std::exp(-0.32 / d.y));
  };
}

// A direction inside pixel (i, j)'s part of the domain (its centre when there), for filling
// partial rim pixels; false for masked pixels.
bool pixel_direction(const Layout& layout, int i, int j, Vec3* d) {
  if (!layout.valid(i, j)) return false;
  if (layout.direction(i + 0.5, j + 0.5, d)) return true;
  for (int n : {8, 64})
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a)
        if (layout.direction(i + (a + 0.5) / n, j + (b + 0.5) / n, d)) return true;
  // A sliver thinner than 1/64 pixel: the pixel's corner nearest the image centre.
  const double x = i + 0.5 < 0.5 * layout.width() ? i + 1.0 : i;
  const double y = j + 0.5 < 0.5 * layout.height() ? j + 1.0 : j;
  return layout.direction(x, y, d);
}

// An image whose channel c is skies[c] at each pixel's centre direction; masked pixels 0.
Image render(const Layout& layout, const std::array<Sky, 3>& skies) {
  Image img(layout.width(), layout.height());
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i) {
      Vec3 d;
      if (!pixel_direction(layout, i, j, &d)) continue;
      for (int c = 0; c < 3; ++c) img.at(c, i, j) = static_cast<float>(skies[c](d));
    }
  return img;
}

// Σ weight · L of channel c, with weight = Ω (energy) or up_weight (horizontal illuminance).
double integral(const Image& img, const Layout& layout, int c, bool up = false) {
  std::vector<double> w(layout.width());
  double sum = 0.0;
  for (int j = 0; j < layout.height(); ++j) {
    layout.row_weights(j, up ? nullptr : w.data(), up ? w.data() : nullptr, nullptr);
    for (int i = 0; i < layout.width(); ++i) sum += w[i] * img.at(c, i, j);
  }
  return sum;
}

// Rows of `layout` that may hold directions within radius_deg of axis: a band around the axis's
// elevation for a lat-long (so that 8192 × 4096 maps stay quick), all rows otherwise.
void candidate_rows(const Layout& layout, const Vec3& axis, double radius_deg, int* j0, int* j1) {
  *j0 = 0;
  *j1 = layout.height();
  if (layout.kind() != LayoutKind::kLatLong) return;
  const double e = elevation_deg(axis), rows_per_deg = layout.height() / 180.0;
  *j0 = std::max(0, static_cast<int>((90.0 - e - radius_deg) * rows_per_deg) - 1);
  *j1 = std::min(layout.height(), static_cast<int>((90.0 - e + radius_deg) * rows_per_deg) + 2);
}

// Σ L·Ω of channel c over the pixels whose centre lies within radius_deg of axis.
double cone_energy(const Image& img, const Layout& layout, int c, const Vec3& axis,
                   double radius_deg) {
  const double cos_r = std::cos(radius_deg * kDeg);
  int j0, j1;
  candidate_rows(layout, axis, radius_deg, &j0, &j1);
  double sum = 0.0;
  for (int j = j0; j < j1; ++j)
    for (int i = 0; i < layout.width(); ++i) {
      Vec3 d;
      if (layout.direction(i + 0.5, j + 0.5, &d) && d.dot(axis) >= cos_r)
        sum += layout.solid_angle(i, j) * img.at(c, i, j);
    }
  return sum;
}

// Energy of a sun drawn into channel `with` over the sky of channel `without`: the cone's
// energy minus the sky background's.
double sun_energy(const Image& img, const Layout& layout, int with, int without,
                  const Vec3& sun, double radius_deg) {
  return cone_energy(img, layout, with, sun, radius_deg) -
         cone_energy(img, layout, without, sun, radius_deg);
}

// Adds energy (L·sr) to the pixel of channel c that sees direction d.
void add_sun_pixel(Image* img, const Layout& layout, int c, const Vec3& d, double energy) {
  double x, y;
  layout.image_point(d, &x, &y);
  const int i = std::min(static_cast<int>(x), layout.width() - 1);
  const int j = std::min(static_cast<int>(y), layout.height() - 1);
  img->at(c, i, j) += static_cast<float>(energy / layout.solid_angle(i, j));
}

// Adds a disc of angular diameter diameter_deg and radiance l to channel c, each pixel weighted
// by its coverage (8 × 8 sub-samples).
void add_sun_disc(Image* img, const Layout& layout, int c, const Vec3& sun, double diameter_deg,
                  double l) {
  const double cos_r = std::cos(0.5 * diameter_deg * kDeg);
  int j0, j1;
  candidate_rows(layout, sun, diameter_deg, &j0, &j1);
  for (int j = j0; j < j1; ++j)
    for (int i = 0; i < layout.width(); ++i) {
      Vec3 d;
      if (!layout.direction(i + 0.5, j + 0.5, &d) || d.dot(sun) < std::cos(diameter_deg * kDeg))
        continue;
      int inside = 0;
      for (int b = 0; b < 8; ++b)
        for (int a = 0; a < 8; ++a)
          inside += layout.direction(i + (a + 0.5) / 8, j + (b + 0.5) / 8, &d) &&
                    d.dot(sun) >= cos_r;
      img->at(c, i, j) += static_cast<float>(l * inside / 64.0);
    }
}

// Angular size (degrees) of the pixel of `layout` that sees direction d: √Ω.
double pixel_deg(const Layout& layout, const Vec3& d) {
  double x, y;
  layout.image_point(d, &x, &y);
  const int i = std::min(static_cast<int>(x), layout.width() - 1);
  const int j = std::min(static_cast<int>(y), layout.height() - 1);
  return std::sqrt(layout.solid_angle(i, j)) / kDeg;
}

double relative(double got, double want) { return std::abs(got - want) / std::abs(want); }

// Measured errors go to the log, for the record of how far inside its tolerance each case is.
void print_measure(const char* what, double value) {
  std::printf("  [measure] %s: %.3g\n", what, value);
}

// Relative energy change of each channel.
void expect_energy_kept(const Image& in, const Layout& lin, const Image& out, const Layout& lout,
                        double tolerance) {
  for (int c = 0; c < 3; ++c) {
    const double want = integral(in, lin, c);
    EXPECT_LE(relative(integral(out, lout, c), want), tolerance) << "channel " << c;
  }
}

const std::array<LayoutKind, 6> kAllKinds{LayoutKind::kLatLong,    LayoutKind::kMirrorBall,
                                          LayoutKind::kAngular,    LayoutKind::kCubeVCross,
                                          LayoutKind::kCubeHCross, LayoutKind::kCubeStrip};

Layout sized(LayoutKind kind, int latlong_width) {
  int w, h;
  default_size(kind, latlong_width, &w, &h);
  return Layout(kind, w, h);
}

// ---- rotations ----

Vec3 apply(const Mat3& r, const Vec3& v) {
  return Vec3(r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z,
              r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
              r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z);
}

// Energy-weighted mean direction of channel c.
Vec3 centroid(const Image& img, const Layout& layout, int c) {
  Vec3 sum(0.0, 0.0, 0.0);
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i) {
      Vec3 d;
      if (layout.direction(i + 0.5, j + 0.5, &d))
        sum += d * (img.at(c, i, j) * layout.solid_angle(i, j));
    }
  return sum;
}

TEST(ResampleRotation, AboutUpShowsInputAzimuthPlusDegrees) {
  // A bright pixel at input azimuth +30° must appear at output azimuth 0.
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  Image in(512, 256);
  const Vec3 spot = direction_from_deg(30.0, 10.0);
  add_sun_pixel(&in, layout, 0, spot, 1.0);
  const Vec3 seen = centroid(in, layout, 0);  // the pixel's centre, within half a pixel of spot
  ResampleOptions opt;
  opt.rotation = rotation_about_up(30.0);
  const Vec3 moved = centroid(resample(in, layout, layout, opt), layout, 0);
  // The spot is shared between two pixels of its row: the centroid keeps its azimuth to rounding,
  // and the vector sum of two directions 0.7° apart rises by ≈ tan e · (0.35°)²/2 ≈ 2e-4°.
  const double pixel = 360.0 / 512;
  EXPECT_NEAR(azimuth_deg(moved), azimuth_deg(seen) - 30.0, 1e-5);
  EXPECT_NEAR(elevation_deg(moved), elevation_deg(seen), 1e-3);
  EXPECT_NEAR(azimuth_deg(moved), 0.0, 0.5 * pixel);
}

TEST(ResampleRotation, MatchesTheDesignFormula) {
  // d_in(φ + deg, e) = R · d_out(φ, e) for the direction formula of docs/conventions.md.
  const Mat3 r = rotation_about_up(47.0);
  for (double phi : {-170.0, -30.0, 0.0, 65.0})
    EXPECT_LT((apply(r, direction_from_deg(phi, 20.0)) - direction_from_deg(phi + 47.0, 20.0)).length(), 1e-12);
}

TEST(ResampleRotation, EulerConventions) {
  // Yaw alone is rotation_about_up.
  const Mat3 yaw = rotation_from_euler(33.0, 0.0, 0.0), up = rotation_about_up(33.0);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(yaw[i][k], up[i][k], 1e-15);
  // Pitch: the output's centre (−Z) shows the input 12° above the horizon.
  EXPECT_LT((apply(rotation_from_euler(0, 12, 0), Vec3(0, 0, -1)) - direction_from_deg(0, 12)).length(),
            1e-12);
  // Roll: the output's zenith shows the input's zenith tilted towards +X.
  const double s = std::sin(8 * kDeg), c = std::cos(8 * kDeg);
  EXPECT_LT((apply(rotation_from_euler(0, 0, 8), Vec3(0, 1, 0)) - Vec3(s, c, 0)).length(), 1e-12);
  // Composition: roll first, in the output frame; yaw last.
  const Vec3 v(0.3, -0.5, 0.81);
  const Vec3 chained = apply(rotation_from_euler(33, 0, 0),
                             apply(rotation_from_euler(0, 12, 0),
                                   apply(rotation_from_euler(0, 0, 8), v)));
  EXPECT_LT((apply(rotation_from_euler(33, 12, 8), v) - chained).length(), 1e-12);
}

TEST(ResampleRotation, PreservesEnergyAndMovesTheSky) {
  // Channel 0: a one-pixel sun alone; 1: a clear sky; 2: a function linear in d.
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  const Vec3 sun = direction_from_deg(40.0, 30.0);
  Image in = render(layout, {[](const Vec3&) { return 0.0; }, clear_sky(sun),
                             [](const Vec3& d) { return 2.0 + d.x; }});
  add_sun_pixel(&in, layout, 0, sun, 0.5);
  ResampleOptions opt;
  opt.rotation = rotation_from_euler(25.0, 10.0, -5.0);
  const Image out = resample(in, layout, layout, opt);
  // Renormalised: exact to the float rounding of the sums.
  expect_energy_kept(in, layout, out, layout, 1e-6);
  // The sun lands where the rotation says, d_out = Rᵀ·d_in: R·(its output centroid) is its input
  // centroid. Its energy sits at the centres of the 2 × 2 output pixels its tilted footprint
  // overlaps, which moves the centroid by a few hundredths of a pixel (0.70°).
  const Vec3 back = apply(opt.rotation, centroid(out, layout, 0)).normalized();
  const double sun_error_deg =
      std::acos(std::clamp(back.dot(centroid(in, layout, 0).normalized()), -1.0, 1.0)) / kDeg;
  print_measure("rotation: sun centroid off by (deg)", sun_error_deg);
  EXPECT_LT(sun_error_deg, 0.05 * 360.0 / 512);
  // Channel 2 is linear in d, so its rotated version is known everywhere: out(d) = in(R·d).
  double worst = 0.0;
  for (int j = 0; j < 256; ++j)
    for (int i = 0; i < 512; ++i) {
      Vec3 d;
      layout.direction(i + 0.5, j + 0.5, &d);
      worst = std::max(worst, std::abs(out.at(2, i, j) - (2.0 + apply(opt.rotation, d).x)));
    }
  print_measure("rotation: worst |L - L_exact| of 2 + x (512x256)", worst);
  // Measured rms 1.5e-4, worst 4.1e-3 next to the input's poles, where the point samples of a
  // lat-long's first row (0.35° from the pole) stand for a whole wedge of the polar cap; the
  // bound is that wedge's spread of 2 + x, sin(0.7°) ≈ 1.2e-2, halved by the slopes.
  EXPECT_LT(worst, 6e-3);
}

// ---- conversions ----

std::vector<Vec3> test_suns();

TEST(Resample, UniformStaysUniformThroughEveryConversion) {
  const Sky one = [](const Vec3&) { return 1.0; };
  for (LayoutKind from : kAllKinds)
    for (LayoutKind to : kAllKinds) {
      const Layout lin = sized(from, 128), lout = sized(to, 96);
      Image in = render(lin, {one, one, one});
      for (int c = 0; c < 3; ++c)
        for (std::size_t k = 0; k < in.pixel_count(); ++k) in.plane(c)[k] *= 1.0f + c;
      const Image out = resample(in, lin, lout);
      double worst = 0.0;
      int bad_masked = 0;
      for (int j = 0; j < lout.height(); ++j)
        for (int i = 0; i < lout.width(); ++i)
          for (int c = 0; c < 3; ++c) {
            if (lout.valid(i, j))
              worst = std::max(worst, std::abs(out.at(c, i, j) / (1.0 + c) - 1.0));
            else
              bad_masked += out.at(c, i, j) != 0.0f;
          }
      // Means of equal values: only float rounding (1e-7) and the renormalisation factor.
      EXPECT_LT(worst, 1e-5) << layout_name(from) << " -> " << layout_name(to);
      EXPECT_EQ(bad_masked, 0) << layout_name(from) << " -> " << layout_name(to);
    }
}

TEST(Resample, IdentityIsACopy) {
  // Footprints of an identity are the input pixels themselves, so even a one-pixel sun stays put.
  const Layout layout(LayoutKind::kLatLong, 256, 128);
  const Vec3 sun = direction_from_deg(-60.0, 20.0);
  Image in = render(layout, {overcast, clear_sky(sun), [](const Vec3& d) { return 1 + d.z; }});
  add_sun_pixel(&in, layout, 0, sun, 1.0);
  const Image out = resample(in, layout, layout);
  double worst = 0.0;
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < in.pixel_count(); ++k)
      worst = std::max(worst, std::abs(out.plane(c)[k] / in.plane(c)[k] - 1.0));
  print_measure("identity: worst relative pixel change", worst);
  // Float rounding of the renormalisation factor.
  EXPECT_LT(worst, 1e-6);
}

TEST(Resample, UpsamplingInterpolatesAndKeepsSubPixelSuns) {
  // 12× and 16× the pixels. Regression: bilinear lookups, used for upsampling at first, lost
  // 1.7 % of a one-pixel sun going into a cube (the ripple of a tent sampled on a tilted grid).
  const Layout lin(LayoutKind::kLatLong, 128, 64), lout(LayoutKind::kLatLong, 512, 256);
  const Layout cube = sized(LayoutKind::kCubeVCross, 512);
  Image in = render(lin, {overcast, overcast, [](const Vec3& d) { return 2.0 + d.x; }});
  const double e_sun = 0.02 * integral(in, lin, 1);
  const std::vector<Vec3> suns = test_suns();
  for (const Vec3& s : suns) add_sun_pixel(&in, lin, 0, s, e_sun);
  const double cone = 3 * 360.0 / 128;  // 3 input pixels: the suns' own size
  for (const Layout* to : {&lout, &cube}) {
    const Image out = resample(in, lin, *to);
    expect_energy_kept(in, lin, out, *to, 1e-6);
    double worst = 0.0;
    for (const Vec3& s : suns)
      worst = std::max(worst, relative(sun_energy(out, *to, 0, 1, s, cone), e_sun));
    print_measure(to == &cube ? "upsampling 128x64 -> cube of 128-px faces: worst sun energy error"
                              : "upsampling 128x64 -> 512x256: worst sun energy error",
                  worst);
    EXPECT_LT(worst, 1e-3);  // measured ≤ 1e-4; the acceptance criterion is 5e-3
  }
  // Smooth, not blocks: 2 + x stays within the interpolation error of its exact values.
  const Image out = resample(in, lin, lout);
  double worst = 0.0;
  for (int j = 16; j < 240; ++j)  // away from the poles, where 2 + x bends in the image
    for (int i = 0; i < 512; ++i) {
      Vec3 d;
      lout.direction(i + 0.5, j + 0.5, &d);
      worst = std::max(worst, std::abs(out.at(2, i, j) - (2.0 + d.x)));
    }
  print_measure("upsampling 128->512: worst |L - L_exact| of 2 + x", worst);
  // Linear pieces on a 2.8° grid (h = 0.049 rad) of a function with |∇²L| ≤ 1: h²/8 ≈ 3e-4,
  // doubled where the limiter flattens the extremum cells at x = ±1. Blocks of input pixels
  // would be off by |∇L|·h/2 ≈ 2.5e-2.
  EXPECT_LT(worst, 2e-3);
}

TEST(Resample, MetadataFollowsTheInput) {
  const Layout lin(LayoutKind::kLatLong, 64, 32), lout = sized(LayoutKind::kCubeVCross, 64);
  Image in(64, 32);
  in.meta.format = "openexr";
  in.meta.layout = "latlong";
  in.meta.orientation_deg = 12.5;
  in.meta.nits_per_unit = 179.0;
  in.meta.extra["capDate"] = "2024:06:01 12:00:00";
  const Image out = resample(in, lin, lout);
  EXPECT_EQ(out.width(), lout.width());
  EXPECT_EQ(out.height(), lout.height());
  EXPECT_EQ(out.meta.layout, std::optional<std::string>("cube-vcross"));
  EXPECT_EQ(out.meta.orientation_deg, std::optional<double>(12.5));
  EXPECT_EQ(out.meta.nits_per_unit, std::optional<double>(179.0));
  EXPECT_EQ(out.meta.extra.at("capDate"), "2024:06:01 12:00:00");
  EXPECT_EQ(out.meta.format, "openexr");
}

TEST(Resample, RejectsAnImageOfAnotherSize) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  EXPECT_THROW(resample(Image(32, 16), layout, layout), UsageError);
}

TEST(Resample, ThreadCountDoesNotChangeTheResult) {
  // Every output pixel is computed on its own and the sums run in fixed chunks: bit-identical.
  const Layout lin(LayoutKind::kLatLong, 256, 128), lout = sized(LayoutKind::kCubeHCross, 256);
  const Vec3 sun = direction_from_deg(10, 45);
  Image in = render(lin, {overcast, clear_sky(sun), overcast});
  add_sun_pixel(&in, lin, 0, sun, 1.0);
  ResampleOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const Image a = resample(in, lin, lout, one), b = resample(in, lin, lout, three);
  int differ = 0;
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < a.pixel_count(); ++k) differ += a.plane(c)[k] != b.plane(c)[k];
  EXPECT_EQ(differ, 0);
}

// ---- sub-pixel suns ----

TEST(ResampleSun, SubPixelSunSurvives8192To512) {
  // Channel 0: overcast sky + a one-pixel sun; 1: the sky alone; 2: sky + a 0.53° disc.
  const Layout lin(LayoutKind::kLatLong, 8192, 4096), lout(LayoutKind::kLatLong, 512, 256);
  const Sky dark = [](const Vec3&) { return 0.0; };
  Image in = render(lin, {overcast, dark, dark});
  for (int c = 1; c < 3; ++c) std::copy(in.plane(0), in.plane(0) + in.pixel_count(), in.plane(c));
  // Why 5 % of the sky's 6π: a sun that dominated the total would be rescued by the global
  // renormalisation; this one must be kept by the local conservation itself.
  const double e_sun = 0.05 * integral(in, lin, 1);
  const Vec3 pixel_sun = direction_from_deg(23.7, 37.3), disc_sun = direction_from_deg(-61.2, 18.9);
  add_sun_pixel(&in, lin, 0, pixel_sun, e_sun);
  add_sun_disc(&in, lin, 2, disc_sun, 0.53, 1.0);
  const double disc_in = sun_energy(in, lin, 2, 1, disc_sun, 1.0);
  const Image out = resample(in, lin, lout);
  // Cone of 3 output pixel widths (3 × 0.70°).
  const double cone = 3 * 360.0 / 512;
  const double pixel_err = relative(sun_energy(out, lout, 0, 1, pixel_sun, cone), e_sun);
  const double disc_err = relative(sun_energy(out, lout, 2, 1, disc_sun, cone), disc_in);
  print_measure("8192->512 pixel sun energy error", pixel_err);
  print_measure("8192->512 disc sun energy error", disc_err);
  EXPECT_LT(pixel_err, 0.005);  // acceptance criterion
  EXPECT_LT(disc_err, 0.005);
  expect_energy_kept(in, lin, out, lout, 1e-6);
}

// A lat-long with an overcast sky and several one-pixel suns (channel 0), the sky alone (1), and
// a clear-sky-like function (2), sent through `via` and back.
struct RoundTrip {
  double worst_sun = 0.0;
  double illuminance_overcast = 0.0;
  double illuminance_clear = 0.0;
};

RoundTrip round_trip(LayoutKind via, int width, const std::vector<Vec3>& suns) {
  const Layout ll(LayoutKind::kLatLong, width, width / 2), mid = sized(via, width);
  const Vec3 clear_sun = direction_from_deg(15.0, 40.0);
  Image in = render(ll, {overcast, overcast, clear_sky(clear_sun)});
  // Why 2 % of the sky each: as in the 8192 case, small enough that the renormalisation cannot
  // hide a local loss.
  const double e_sun = 0.02 * integral(in, ll, 1);
  for (const Vec3& s : suns) add_sun_pixel(&in, ll, 0, s, e_sun);
  const Image back = resample(resample(in, ll, mid), mid, ll);
  RoundTrip r;
  for (const Vec3& s : suns) {
    // 3 widths of the coarser pixel on the way (an angular map's are twice the lat-long's).
    const double cone = 3 * std::max(360.0 / width, pixel_deg(mid, s));
    r.worst_sun = std::max(r.worst_sun, relative(sun_energy(back, ll, 0, 1, s, cone), e_sun));
  }
  r.illuminance_overcast = relative(integral(back, ll, 1, true), integral(in, ll, 1, true));
  r.illuminance_clear = relative(integral(back, ll, 2, true), integral(in, ll, 2, true));
  return r;
}

// Suns over the whole sphere (a Fibonacci lattice), so over many sub-pixel phases and face
// positions, far enough apart (≥ 30°) that their cones never overlap.
std::vector<Vec3> test_suns() {
  std::vector<Vec3> s;
  const int n = 24;
  for (int k = 0; k < n; ++k) {
    const double y = 1.0 - (k + 0.5) * 2.0 / n, r = std::sqrt(1.0 - y * y), a = 2.39996 * k + 0.1;
    s.emplace_back(r * std::cos(a), y, r * std::sin(a));
  }
  return s;
}

void expect_round_trip(LayoutKind via, const std::vector<Vec3>& suns) {
  const RoundTrip r = round_trip(via, 1024, suns);
  std::printf("  [measure] %s round trip: sun %.3g, overcast E_h %.3g, clear E_h %.3g\n",
              std::string(layout_name(via)).c_str(), r.worst_sun, r.illuminance_overcast,
              r.illuminance_clear);
  // The acceptance criteria (0.5 %).
  EXPECT_LT(r.worst_sun, 0.005) << layout_name(via);
  EXPECT_LT(r.illuminance_overcast, 0.005) << layout_name(via);
  EXPECT_LT(r.illuminance_clear, 0.005) << layout_name(via);
}

TEST(ResampleSun, CubeRoundTripsKeepSunAndIlluminance) {
  for (LayoutKind via : {LayoutKind::kCubeVCross, LayoutKind::kCubeHCross, LayoutKind::kCubeStrip})
    expect_round_trip(via, test_suns());
}

TEST(ResampleSun, SunsOnCubeSeamsKeepTheirEnergy) {
  // Exactly on the front/right edge, on a corner, and at the top face's centre (a lat-long's
  // pole): where footprints straddle faces or wrap round a pole.
  const double h = 1.0 / std::sqrt(2.0), t = 1.0 / std::sqrt(3.0);
  expect_round_trip(LayoutKind::kCubeVCross,
                    {Vec3(h, 0.0, -h), Vec3(t, t, -t), Vec3(0.0, 1.0, 0.0), Vec3(-t, -t, t)});
}

TEST(ResampleSun, DiscSunsAtTheZenithKeepTheirEnergy) {
  // Regression: footprints around a lat-long's pole are long, thin and bent; with straight edges
  // (and with splitting them, which left gaps beside unsplit neighbours) a 0.53° sun 4° from the
  // zenith lost 0.4 %, and 0.9 % at azimuth 30° when only edges within 10 lengths were followed.
  const Layout ll(LayoutKind::kLatLong, 1024, 512), cube = sized(LayoutKind::kCubeVCross, 1024);
  // (azimuth, degrees from the zenith)
  const std::pair<double, double> positions[] = {{17, 0}, {17, 0.3}, {17, 4}, {30, 4}};
  for (const auto& [az_deg, off_deg] : positions) {
    const Vec3 sun = direction_from_deg(az_deg, 90.0 - off_deg);
    Image in = render(ll, {overcast, overcast, overcast});
    add_sun_disc(&in, ll, 0, sun, 0.53, 3000.0);  // ≈ 1 % of the sky's energy
    const double want = sun_energy(in, ll, 0, 1, sun, 1.5);
    const Image mid = resample(in, ll, cube), back = resample(mid, cube, ll);
    const double in_cube = relative(sun_energy(mid, cube, 0, 1, sun, 1.5), want);
    const double round_trip = relative(sun_energy(back, ll, 0, 1, sun, 1.5), want);
    std::printf("  [measure] disc sun %.1f deg from the zenith: cube %.2g, round trip %.2g\n",
                off_deg, in_cube, round_trip);
    // Measured ≤ 2.5e-5; footprint edges near the pole are followed to 1e-3 px, which bounds
    // the solid angle of a footprint one pixel thick to ~1e-3, and a sun spans several.
    EXPECT_LT(in_cube, 1e-3) << off_deg;
    EXPECT_LT(round_trip, 1e-3) << off_deg;
  }
}

TEST(ResampleSun, DiscRoundTripsKeepSunAndIlluminance) {
  // Suns in the disc's well-resolved half (its rim is the single direction +Z).
  std::vector<Vec3> suns;
  for (const Vec3& s : test_suns())
    if (s.z < -0.3) suns.push_back(s);
  for (LayoutKind via : {LayoutKind::kMirrorBall, LayoutKind::kAngular})
    expect_round_trip(via, suns);
}

}  // namespace
}  // namespace probe
