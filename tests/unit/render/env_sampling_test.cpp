// Environment importance sampling: the sampled pixels follow luminance × solid angle (chi-square),
// the density per steradian is exact (∫ pdf dΩ = 1 and E[1/pdf] = 4π, which a wrong Jacobian
// fails), and the Monte Carlo horizontal illuminance equals PhotometryPass's exact band sums.
#include "probe/render/env_sampling.h"

#include "probe/core/error.h"
#include "probe/photometry/photometry.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace probe {
namespace {

const std::array<double, 3> kW{0.2126, 0.7152, 0.0722};

// A map with smooth variation, a hot spot (a "sun") and colour; every pixel positive.
Image test_map(const Layout& layout, double sun_gain, double sun_cos = 0.995) {
  Image img(layout.width(), layout.height());
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i) {
      Vec3 d;
      if (!layout.pixel_direction(i, j, &d)) continue;
      const double base = 1.2 + 0.8 * d.y + 0.3 * std::sin(3 * d.x);
      const Vec3 sun(0.3, 0.8, -0.52);
      const double s = (d.dot(sun.normalized()) > sun_cos) ? sun_gain : 0.0;
      img.at(0, i, j) = static_cast<float>(base * 1.1 + s);
      img.at(1, i, j) = static_cast<float>(base + s);
      img.at(2, i, j) = static_cast<float>(base * 0.7 + s);
    }
  return img;
}

double lum(const Image& img, int i, int j) {
  return kW[0] * img.at(0, i, j) + kW[1] * img.at(1, i, j) + kW[2] * img.at(2, i, j);
}

class EnvSamplingLayouts : public ::testing::TestWithParam<LayoutKind> {};

TEST_P(EnvSamplingLayouts, HistogramFollowsLuminanceTimesSolidAngle) {
  int w, h;
  default_size(GetParam(), 32, &w, &h);
  const Layout layout(GetParam(), w, h);
  const Image img = test_map(layout, 20.0);
  EnvSampler s(img, layout, kW);
  ASSERT_TRUE(s.usable());
  std::vector<double> expect(static_cast<std::size_t>(w) * h);
  double total = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) total += expect[j * w + i] = lum(img, i, j) * layout.solid_angle(i, j);
  EXPECT_NEAR(s.total(), total, 1e-9 * total);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 400000;
  std::vector<int> hist(expect.size());
  for (int k = 0; k < n; ++k) {
    EnvSample e;
    if (s.sample(u(rng), u(rng), u(rng), u(rng), &e)) ++hist[e.y * w + e.x];
  }
  double chi2 = 0;
  int dof = -1;
  for (std::size_t k = 0; k < expect.size(); ++k) {
    const double m = n * expect[k] / total;
    EXPECT_NEAR(s.pixel_probability(k % w, k / w), expect[k] / total, 1e-12 * expect[k] / total) << k;
    if (m < 5) continue;  // chi-square needs expected counts ≥ 5
    chi2 += (hist[k] - m) * (hist[k] - m) / m;
    ++dof;
  }
  // The chi-square statistic has mean dof and sd sqrt(2 dof): 6 sd is a false alarm < 1e-8.
  EXPECT_LT(chi2, dof + 6 * std::sqrt(2.0 * dof)) << "dof " << dof;
}

TEST_P(EnvSamplingLayouts, DensityPerSteradianIsExact) {
  int w, h;
  default_size(GetParam(), 32, &w, &h);
  const Layout layout(GetParam(), w, h);
  const Image img = test_map(layout, 0.0);  // no hot spot: low variance estimates
  EnvSampler s(img, layout, kW);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 200000;
  // ∫ pdf dΩ over uniform directions (4π · mean pdf) and E_pdf[1/pdf] = ∫ dΩ = 4π.
  double sum_pdf = 0, sum_pdf2 = 0, sum_inv = 0, sum_inv2 = 0;
  int failed = 0;
  for (int k = 0; k < n; ++k) {
    const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
    const double p = 4 * kPi * s.pdf(Vec3(r * std::cos(phi), z, r * std::sin(phi)));
    sum_pdf += p;
    sum_pdf2 += p * p;
    EnvSample e;
    if (!s.sample(u(rng), u(rng), u(rng), u(rng), &e)) { ++failed; continue; }
    // The density sample() reports is the one pdf() gives for its direction.
    if (k < 2000) {
      EXPECT_NEAR(s.pdf(e.direction), e.pdf, 1e-6 * e.pdf) << k;
    }
    const double inv = 1 / e.pdf;
    sum_inv += inv;
    sum_inv2 += inv * inv;
  }
  const double m1 = sum_pdf / n, se1 = std::sqrt((sum_pdf2 / n - m1 * m1) / n);
  const double m2 = sum_inv / n, se2 = std::sqrt((sum_inv2 / n - m2 * m2) / n);
  // 5 standard errors; the disc layouts' rim pixels carry an approximate in-domain area
  // (env_sampling.h), worth < 0.5 % of the sphere at this size: allowed on top for them.
  const bool disc = GetParam() == LayoutKind::kMirrorBall || GetParam() == LayoutKind::kAngular;
  EXPECT_NEAR(m1, 1.0, 5 * se1 + (disc ? 5e-3 : 0.0));
  EXPECT_NEAR(m2, 4 * kPi, 5 * se2 + (disc ? 4 * kPi * 5e-3 : 0.0));
  EXPECT_LE(failed, disc ? n / 1000 : 0);
}

TEST_P(EnvSamplingLayouts, HorizontalIlluminanceMatchesPhotometryPass) {
  int w, h;
  default_size(GetParam(), 64, &w, &h);
  const Layout layout(GetParam(), w, h);
  const Image img = test_map(layout, 200.0);
  EnvSampler s(img, layout, kW);
  const double ref = measure(img, layout, kW).horizontal_up();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    EnvSample e;
    double v = 0;
    if (s.sample(u(rng), u(rng), u(rng), u(rng), &e)) {
      double x, y;
      layout.image_point(e.direction, &x, &y);  // nearest-pixel lookup, as a renderer does
      const int i = std::min(w - 1, static_cast<int>(x)), j = std::min(h - 1, static_cast<int>(y));
      v = lum(img, i, j) * std::max(0.0, e.direction.y) / e.pdf;
    }
    sum += v;
    sum2 += v * v;
  }
  const double m = sum / n, se = std::sqrt((sum2 / n - m * m) / n);
  const bool disc = GetParam() == LayoutKind::kMirrorBall || GetParam() == LayoutKind::kAngular;
  // 5 standard errors (+0.5 % for the disc rims' approximate area, see above).
  EXPECT_NEAR(m, ref, 5 * se + (disc ? 5e-3 * ref : 0.0)) << "se " << se;
  EXPECT_LT(se, 0.01 * ref);  // importance sampling by luminance keeps the hot spot cheap
}

// A split map (light splitting): the two parts partition the pixels, each part's probabilities
// follow its pixels' luminance × solid angle, each sampler's density is exact (∫ pdf dΩ over the
// sphere = 2, one per part; E[1/pdf] over each part's samples = its solid angle), and the two
// estimates of the horizontal illuminance add up to PhotometryPass's exact band sums.
TEST_P(EnvSamplingLayouts, SplitPartsAreExactAndAddUp) {
  int w, h;
  default_size(GetParam(), 128, &w, &h);
  const Layout layout(GetParam(), w, h);
  const Image img = test_map(layout, 2000.0, std::cos(3 * kPi / 180));  // a 3° sun: 0.07 % of the sphere
  const double t = bright_threshold(img, layout, kW);
  ASSERT_TRUE(std::isfinite(t));
  EnvSampler s(img, layout, kW, t);
  ASSERT_EQ(s.parts(), 2);
  double omega[2] = {0, 0}, total[2] = {0, 0};
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const int part = lum(img, i, j) > t ? 1 : 0;
      omega[part] += layout.solid_angle(i, j);
      total[part] += lum(img, i, j) * layout.solid_angle(i, j);
    }
  for (int j = 0; j < h; j += 3)
    for (int i = 0; i < w; i += 3) {
      const int part = lum(img, i, j) > t ? 1 : 0;
      EXPECT_NEAR(s.pixel_probability(i, j), lum(img, i, j) * layout.solid_angle(i, j) / total[part], 1e-6);
    }
  EXPECT_NEAR(s.part_total(0), total[0], 1e-9 * total[0]);
  EXPECT_NEAR(s.part_total(1), total[1], 1e-9 * total[1]);
  EXPECT_LT(omega[1], 1e-3 * 4 * kPi * 1.0001);  // the bright part is at most 0.1 % of the sphere
  const double ref = measure(img, layout, kW).horizontal_up();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 200000;
  double sum_pdf = 0, sum_pdf2 = 0, e_sum = 0, e_var = 0;
  const bool disc = GetParam() == LayoutKind::kMirrorBall || GetParam() == LayoutKind::kAngular;
  for (int part = 0; part < 2; ++part) {
    double inv = 0, inv2 = 0, v = 0, v2 = 0;
    for (int k = 0; k < n; ++k) {
      EnvSample e;
      const double u1 = u(rng), u2 = u(rng), u3 = u(rng), u4 = u(rng);
      if (!(part == 0 ? s.sample(u1, u2, u3, u4, &e) : s.sample_bright(u1, u2, u3, u4, &e))) continue;
      ASSERT_EQ(lum(img, e.x, e.y) > t ? 1 : 0, part);
      if (k < 1000) {
        EXPECT_NEAR(s.pdf(e.direction), e.pdf, 1e-6 * e.pdf) << k;
      }
      inv += 1 / e.pdf;
      inv2 += 1 / (e.pdf * e.pdf);
      double x, y;
      layout.image_point(e.direction, &x, &y);
      const int i = std::min(w - 1, static_cast<int>(x)), j = std::min(h - 1, static_cast<int>(y));
      const double c = lum(img, i, j) * std::max(0.0, e.direction.y) / e.pdf;
      v += c;
      v2 += c * c;
    }
    const double m = inv / n, se = std::sqrt((inv2 / n - m * m) / n);
    // 5 standard errors (+0.5 % of the sphere for the disc rims' approximate area).
    EXPECT_NEAR(m, omega[part], 5 * se + (disc ? 4 * kPi * 5e-3 : 0.0)) << "part " << part;
    e_sum += v / n;
    e_var += (v2 / n - (v / n) * (v / n)) / n;
  }
  for (int k = 0; k < n; ++k) {
    const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
    const double p = 4 * kPi * s.pdf(Vec3(r * std::cos(phi), z, r * std::sin(phi)));
    sum_pdf += p;
    sum_pdf2 += p * p;
  }
  const double m1 = sum_pdf / n, se1 = std::sqrt((sum_pdf2 / n - m1 * m1) / n);
  EXPECT_NEAR(m1, 2.0, 5 * se1 + (disc ? 1e-2 : 0.0));
  EXPECT_NEAR(e_sum, ref, 5 * std::sqrt(e_var) + (disc ? 5e-3 * ref : 0.0));
}

INSTANTIATE_TEST_SUITE_P(All, EnvSamplingLayouts,
                         ::testing::Values(LayoutKind::kLatLong, LayoutKind::kCubeVCross, LayoutKind::kCubeStrip,
                                           LayoutKind::kMirrorBall, LayoutKind::kAngular));

TEST(EnvSampling, BlackMapIsNotUsable) {
  const Layout layout(LayoutKind::kLatLong, 16, 8);
  EnvSampler s(Image(16, 8), layout, kW);
  EXPECT_FALSE(s.usable());
  EnvSample e;
  EXPECT_FALSE(s.sample(0.5, 0.5, 0.5, 0.5, &e));
  EXPECT_EQ(s.pdf(Vec3(0, 1, 0)), 0.0);
}

// The tables: 8 bytes a pixel + 24 a row + 16 a column (+ 16 a bright pixel), as counted by table_bytes();
// for a 16k lat-long map that is 0.67× its float RGB image, within the 1× bound.
TEST(EnvSampling, TablesAreTwoThirdsOfTheFloatImage) {
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  Image img(512, 256);
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < img.pixel_count(); ++k) img.plane(c)[k] = 1.0f;
  img.at(1, 3, 4) = 1e9f;
  EnvSampler s(img, layout, kW, 1e6);
  ASSERT_EQ(s.parts(), 2);
  EXPECT_EQ(s.memory_bytes(), EnvSampler::table_bytes(512, 256, 1));
  EXPECT_EQ(EnvSampler::table_bytes(512, 256, 1), 512u * 256u * 8u + 256u * 24u + 8u + 512u * 16u + 16u);
  const double image16k = 16384.0 * 8192.0 * 3 * sizeof(float);
  EXPECT_LE(EnvSampler::table_bytes(16384, 8192, 0), 0.67 * image16k);
  // A sun left in the map adds at most 0.1 % of the sphere's pixels (bright_threshold).
  EXPECT_LE(EnvSampler::table_bytes(16384, 8192, 16384u * 8192u / 1000), image16k);
}

// The alias tables pick each pixel with the probability pixel_probability() reports (which the
// densities use): read back from the tables, exact up to the float thresholds, for every pixel,
// on maps with zero pixels, empty rows and a bright part; and a chi-square of 10^6 samples.
TEST(EnvSampling, AliasTablesRealiseThePixelProbabilities) {
  for (LayoutKind kind : {LayoutKind::kLatLong, LayoutKind::kCubeVCross, LayoutKind::kAngular}) {
    int w, h;
    default_size(kind, 128, &w, &h);
    const Layout layout(kind, w, h);
    Image img = test_map(layout, 5000.0, std::cos(5 * kPi / 180));
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(0, 1);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const double r = u(rng);
        const float g = r < 0.2 ? 0.0f : static_cast<float>(std::exp(8 * u(rng) - 4));  // 20 % zeros, 1e-2..1e2
        if (j == h / 3) for (int c = 0; c < 3; ++c) img.at(c, i, j) = 0.0f;  // an empty row
        else if (img.at(1, i, j) < 100) for (int c = 0; c < 3; ++c) img.at(c, i, j) *= g;
      }
    const double t0 = bright_threshold(img, layout, kW), t = std::isfinite(t0) ? t0 : 1000.0;
    const EnvSampler s(img, layout, kW, t);
    ASSERT_EQ(s.parts(), 2) << layout_name(kind);
    double sum[2] = {0, 0}, worst = 0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const double p = s.pixel_probability(i, j), q = s.realised_probability(i, j);
        if (p == 0) {
          EXPECT_EQ(q, 0.0) << i << "," << j;
          continue;
        }
        worst = std::max(worst, std::abs(q / p - 1));
        sum[lum(img, i, j) > t ? 1 : 0] += p;
      }
    EXPECT_LT(worst, 1e-6) << layout_name(kind);
    EXPECT_NEAR(sum[0], 1.0, 1e-9);
    EXPECT_NEAR(sum[1], 1.0, 1e-9);
    // Samples of part 0 follow its probabilities; zero pixels and the empty row are never hit.
    const int n = 1000000;
    std::vector<int> hist(static_cast<std::size_t>(w) * h);
    for (int k = 0; k < n; ++k) {
      EnvSample e;
      if (s.sample(u(rng), u(rng), u(rng), u(rng), &e)) ++hist[static_cast<std::size_t>(e.y) * w + e.x];
    }
    double chi2 = 0;
    int dof = -1;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const int c = hist[static_cast<std::size_t>(j) * w + i];
        const bool bright = lum(img, i, j) > t;
        const double m = bright ? 0.0 : n * s.pixel_probability(i, j);
        if (m == 0) {
          EXPECT_EQ(c, 0) << i << "," << j;
          continue;
        }
        if (m < 5) continue;
        chi2 += (c - m) * (c - m) / m;
        ++dof;
      }
    EXPECT_LT(chi2, dof + 6 * std::sqrt(2.0 * dof)) << "dof " << dof;
  }
}

// latlong_pdf() (the renderer's escape path) is pdf_at() and pdf() of the pixel's directions.
TEST(EnvSampling, LatLongPdfIsPdfAt) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  const Image img = test_map(layout, 3000.0, std::cos(3 * kPi / 180));
  const EnvSampler s(img, layout, kW, bright_threshold(img, layout, kW));
  ASSERT_EQ(s.parts(), 2);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) {
      Vec3 d;
      layout.pixel_direction(i, j, &d);
      EXPECT_DOUBLE_EQ(s.latlong_pdf(i, j), s.pdf_at(i + 0.5, j + 0.5));
      EXPECT_DOUBLE_EQ(s.latlong_pdf(i, j), s.pdf(d));
      EXPECT_NEAR(s.latlong_pdf(i, j) * layout.solid_angle(i, j), s.pixel_probability(i, j), 1e-12);
    }
  EXPECT_EQ(s.latlong_pdf(-1, 0), 0.0);
  EXPECT_EQ(s.latlong_pdf(0, 32), 0.0);
}

// The split threshold: a sun (a 0.5° disc of luminance 1e5 in a sky of 1) is split off at
// every resolution, and only its pixels go to the bright part; a map without a dominant compact
// source (uniform; a bright patch holding under 10 % of the light; a wide bright region larger
// than 0.1 % of the sphere) is not split.
TEST(EnvSampling, BrightThresholdSplitsASunOnly) {
  for (int w : {256, 2048}) {
    const Layout layout(LayoutKind::kLatLong, w, w / 2);
    Image img(w, w / 2);
    const Vec3 sun = Vec3(0.3, 0.6, -0.5).normalized();
    const double cos_r = std::cos(0.25 * kPi / 180);
    int sun_pixels = 0;
    for (int j = 0; j < w / 2; ++j)
      for (int i = 0; i < w; ++i) {
        Vec3 d;
        layout.pixel_direction(i, j, &d);
        const bool in_sun = d.dot(sun) > cos_r || (i == static_cast<int>(std::floor((std::atan2(sun.x, -sun.z) / (2 * kPi) + 0.5) * w)) &&
                                                    j == static_cast<int>(std::floor((0.5 - std::asin(sun.y) / kPi) * w / 2)));
        sun_pixels += in_sun;
        for (int c = 0; c < 3; ++c) img.at(c, i, j) = in_sun ? 1e5f : 1.0f;
      }
    const double t = bright_threshold(img, layout, kW);
    ASSERT_TRUE(std::isfinite(t)) << w;
    EXPECT_GT(t, 1.0);
    EXPECT_LT(t, 1e5);
    EnvSampler s(img, layout, kW, t);
    EXPECT_EQ(s.parts(), 2);
    // The sky, every pixel of it: part 0 holds L = 1 over the sphere less the sun's pixels, whose
    // solid angle is part 1's total / 1e5. 1e-3 of 4π: the pixels' solid angles summed in
    // floating point (~1e-12) are far inside it; a sun pixel left in part 0 would add 1e5 × Ω,
    // ≥ 0.4 at these sizes, far outside.
    EXPECT_NEAR(s.part_total(0), 4 * kPi - s.part_total(1) / 1e5, 1e-3);
    EXPECT_GE(sun_pixels, 1);
  }
  const Layout layout(LayoutKind::kLatLong, 256, 128);
  Image img(256, 128);
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < img.pixel_count(); ++k) img.plane(c)[k] = 1.0f;
  EXPECT_EQ(bright_threshold(img, layout, kW), HUGE_VAL);  // uniform
  for (int c = 0; c < 3; ++c) img.at(c, 100, 40) = 50.0f;  // one pixel of 50: ~0.01 % of the light
  EXPECT_EQ(bright_threshold(img, layout, kW), HUGE_VAL);
  for (int j = 20; j < 60; ++j)
    for (int i = 0; i < 256; ++i)
      for (int c = 0; c < 3; ++c) img.at(c, i, j) = 100.0f;  // a bright band: 30 % of the sphere
  EXPECT_EQ(bright_threshold(img, layout, kW), HUGE_VAL);
}

TEST(EnvSampling, SizeMismatchIsDataError) {
  const Layout layout(LayoutKind::kLatLong, 16, 8);
  EXPECT_THROW(EnvSampler(Image(8, 8), layout, kW), DataError);
}

}  // namespace
}  // namespace probe
