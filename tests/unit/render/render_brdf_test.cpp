// Tabulated BRDFs: the paper's (σ, ϑ, φ) coordinates on hand-worked cases, the file format's
// round trip and errors, trilinear evaluation, and the Lambert table rendering exactly the
// analytic Lambert image.
#include "probe/render/render_brdf.h"

#include "probe/core/error.h"
#include "probe/render/render.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace probe {
namespace {

TEST(BrdfCoordinates, HandWorkedCases) {
  // Normal +Z, light at σ = 30° in the xz plane: mirror direction (−sin 30°, 0, cos 30°).
  const Vec3 n(0, 0, 1), wi(0.5, 0, std::sqrt(0.75));
  double s, t, p;
  brdf_coordinates(n, wi, Vec3(-0.5, 0, std::sqrt(0.75)), &s, &t, &p);
  EXPECT_NEAR(s, 30, 1e-9);
  EXPECT_NEAR(t, 0, 1e-6);
  brdf_coordinates(n, wi, n, &s, &t, &p);  // the view along the normal: 30° from the mirror, towards n
  EXPECT_NEAR(t, 30, 1e-9);
  EXPECT_NEAR(p, 0, 1e-9);
  brdf_coordinates(n, wi, Vec3(0, 1, 0), &s, &t, &p);  // out of the plane, on the n × wi side
  EXPECT_NEAR(t, 90, 1e-9);
  EXPECT_NEAR(p, 90, 1e-9);
  brdf_coordinates(n, wi, Vec3(0, -1, 0), &s, &t, &p);
  EXPECT_NEAR(p, 270, 1e-9);
  brdf_coordinates(n, wi, Vec3(1, 0, 0), &s, &t, &p);  // in the plane, past the normal from m
  EXPECT_NEAR(t, 120, 1e-9);
  EXPECT_NEAR(p, 0, 1e-9);
  brdf_coordinates(n, wi, Vec3(-1, 0, 0), &s, &t, &p);  // in the plane, away from the normal
  EXPECT_NEAR(t, 60, 1e-9);
  EXPECT_NEAR(p, 180, 1e-9);
}

TEST(BrdfTable, RoundTripAndTrilinear) {
  const BrdfTable t = make_brdf_table("paint", 0.8, 0.05);
  const BrdfTable u = parse_brdf_table(dump_brdf_table(t, "test"), "x.brdf");
  EXPECT_EQ(u.sigma_deg, t.sigma_deg);
  EXPECT_EQ(u.theta_deg, t.theta_deg);
  EXPECT_EQ(u.phi_deg, t.phi_deg);
  ASSERT_EQ(u.rgb.size(), t.rgb.size());
  for (std::size_t k = 0; k < t.rgb.size(); ++k) EXPECT_FLOAT_EQ(u.rgb[k], t.rgb[k]);
  // At a node, the node's value; halfway between two ϑ nodes, their mean (the lobe is φ-, σ-free).
  const double x0 = t.theta_deg[3] * kPi / 180, x1 = t.theta_deg[4] * kPi / 180, w = 0.05;
  const double b0 = 0.03 * 0.8 + 0.4 * std::exp(-x0 * x0 / (2 * w * w)) / (2 * w * w);
  const double b1 = 0.03 * 0.8 + 0.4 * std::exp(-x1 * x1 / (2 * w * w)) / (2 * w * w);
  EXPECT_NEAR(t.eval(35, t.theta_deg[3], 100)[1], b0, 1e-5 * b0);
  EXPECT_NEAR(t.eval(35, 0.5 * (t.theta_deg[3] + t.theta_deg[4]), 100)[1], 0.5 * (b0 + b1), 1e-5 * b0);
  EXPECT_NEAR(t.eval(35, 179.9, 359)[0], 0.30 * 0.8, 1e-6);  // far from the lobe: the red base
}

// Energy of the shipped tables: the directional albedo a(σ) = (1/π) ∫ B(σ, view) cos θ_view dω
// by a midpoint rule over the view hemisphere (independent of the sampler). The Lambert table:
// its albedo 0.8 exactly (∫ cos dω = π). The paint table (0.8, w = 0.1 rad): never above 1 (no
// energy created), and the analytic value of its formula, base + ½ · 0.8 · cos σ for the red
// coat (the Gaussian lobe holds π · ½ albedo about the mirror direction, where cos θ_view ≈
// cos σ to w²/2 = 0.5 %), within 2 % while the whole lobe is above the horizon (σ ≤ 70°):
// measured 0.2-0.5 %, the error of interpolating the lobe linearly between ϑ nodes. (The
// generator's earlier grid, doubling its step away from the mirror, gave the lobe 25 % too
// much energy; this test caught it.)
TEST(BrdfTable, ShippedTablesConserveEnergy) {
  for (const char* kind : {"lambert", "paint"}) {
    const BrdfTable t = make_brdf_table(kind, 0.8, 0.1);
    for (double sigma : {0.0, 30.0, 50.0, 70.0, 85.0}) {
      const double sr = sigma * kPi / 180;
      const Vec3 n(0, 0, 1), wi(std::sin(sr), 0, std::cos(sr));
      std::array<double, 3> a{0, 0, 0};
      const int nt = 720, np = 720;  // 0.125° in θ, 0.5° in φ: resolves a 5.7° lobe
      for (int it = 0; it < nt; ++it)
        for (int ip = 0; ip < np; ++ip) {
          const double th = (it + 0.5) / nt * kPi / 2, ph = (ip + 0.5) / np * 2 * kPi;
          const Vec3 wo(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
          double s, tt, p;
          brdf_coordinates(n, wi, wo, &s, &tt, &p);
          const auto b = t.eval(s, tt, p);
          const double w = std::cos(th) * std::sin(th) * (kPi / 2 / nt) * (2 * kPi / np) / kPi;
          for (int c = 0; c < 3; ++c) a[c] += b[c] * w;
        }
      for (int c = 0; c < 3; ++c) EXPECT_LE(a[c], 1.0) << kind << " sigma " << sigma;
      if (std::string(kind) == "lambert") {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], 0.8, 1e-4) << "sigma " << sigma;  // the rule's error
      } else if (sigma <= 70) {
        const double want = 0.30 * 0.8 + 0.5 * 0.8 * std::cos(sr);
        EXPECT_NEAR(a[0], want, 0.02 * want) << "sigma " << sigma;
      }
    }
  }
}

TEST(BrdfTable, BadFilesAreDataErrors) {
  EXPECT_THROW(parse_brdf_table("hello\n", "a"), DataError);
  EXPECT_THROW(parse_brdf_table("probe-brdf/1\nsigma_deg 0 90\ntheta_deg 0 180\nphi_deg 0\n1 1 1\n", "a"), DataError);
  EXPECT_THROW(parse_brdf_table("probe-brdf/1\nsigma_deg 0 0\ntheta_deg 0\nphi_deg 0\n1 1 1\n1 1 1\n", "a"), DataError);
  EXPECT_THROW(parse_brdf_table("probe-brdf/1\nsigma_deg 0\ntheta_deg 0\nphi_deg 0\n1 -1 1\n", "a"), DataError);
  EXPECT_THROW(parse_brdf_table("probe-brdf/1\nsigma_deg 0\ntheta_deg 0\nphi_deg 0\n1 1\n", "a"), DataError);
  EXPECT_NO_THROW(parse_brdf_table("probe-brdf/1\n# c\nsigma_deg 0\ntheta_deg 0\nphi_deg 0\n1 1 1\n", "a"));
  EXPECT_THROW(read_brdf_table("/nonexistent/x.brdf"), IoError);
  EXPECT_THROW(make_brdf_table("velvet", 0.5, 0.1), UsageError);
}

// The table's sampler: its density integrates to 1 over the hemisphere, and it is the density
// sample() draws from (E[1/pdf] over the samples above the surface = 2π, which a wrong cell
// solid angle or frame fails), at grazing, oblique and normal views.
TEST(BrdfSampler, DensityIsExact) {
  const BrdfTable t = make_brdf_table("paint", 0.8, 0.08);
  const BrdfSampler smp(t);
  EXPECT_EQ(BrdfSampler(make_brdf_table("lambert", 0.5, 0.1)).lobe_probability(30), 0.0);
  EXPECT_GT(smp.lobe_probability(30), 0.5);
  const Vec3 n(0, 0, 1);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  for (double view_deg : {0.0, 35.0, 80.0}) {
    const double v = view_deg * kPi / 180;
    const Vec3 wo(std::sin(v), 0.0, std::cos(v));
    const int count = 200000;
    double s1 = 0, s1q = 0, s2 = 0, s2q = 0;
    for (int k = 0; k < count; ++k) {
      // Uniform hemisphere directions: E[2π pdf] = ∫ pdf dΩ.
      const double z = u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
      const double a = 2 * kPi * smp.pdf(n, wo, Vec3(r * std::cos(phi), r * std::sin(phi), z));
      s1 += a;
      s1q += a * a;
      Vec3 wi;
      double b = 0;
      if (smp.sample(n, wo, u(rng), u(rng), &wi)) b = 1 / smp.pdf(n, wo, wi);
      s2 += b;
      s2q += b * b;
    }
    const double m1 = s1 / count, e1 = std::sqrt((s1q / count - m1 * m1) / count);
    const double m2 = s2 / count, e2 = std::sqrt((s2q / count - m2 * m2) / count);
    EXPECT_NEAR(m1, 1.0, 5 * e1 + 1e-3) << view_deg;        // 5 standard errors
    EXPECT_NEAR(m2, 2 * kPi, 5 * e2 + 1e-3) << view_deg;
  }
}

// The Lambert table samples and evaluates like the analytic Lambert (same random numbers), so
// the two images agree pixel by pixel to float rounding, in a map with a sun, a light, a ground.
TEST(BrdfTable, LambertTableRendersTheAnalyticLambert) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image env(64, 32);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i)
      for (int c = 0; c < 3; ++c) env.at(c, i, j) = static_cast<float>(0.5 + 0.02 * j + (i == 10 && j == 9 ? 400 : 0));
  const std::array<double, 3> w{0.2126, 0.7152, 0.0722};
  RenderSettings s;
  s.width = s.height = 40;
  s.spp = 8;
  s.albedo = 0.6;
  const std::vector<RenderLight> lights{{Vec3(0.3, 0.7, -0.4).normalized(), {3, 3, 3}}};
  const Image a = Scene(env, layout, w, lights, s).render();
  s.material = MaterialKind::kTable;
  s.table = std::make_shared<BrdfTable>(make_brdf_table("lambert", 0.6, 0.1));
  const Image b = Scene(env, layout, w, lights, s).render();
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < a.pixel_count(); ++k)
      EXPECT_NEAR(b.plane(c)[k], a.plane(c)[k], 1e-5 * a.plane(c)[k] + 1e-7) << k;  // float table value 0.6
}

}  // namespace
}  // namespace probe
