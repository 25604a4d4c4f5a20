// Reference renderer: the furnace (a Lambertian sphere in a uniform map is ρ·L), the cosine law
// of a directional light pixel by pixel, a delta sun's sharp shadow, determinism, and the Monte
// Carlo irradiance against the exact band integrals of PhotometryPass plus the lights. The
// camera, the sphere and the shadow geometry are recomputed here from the documented
// conventions (render.h), independently of the renderer's code.
#include "probe/render/render.h"

#include "probe/core/error.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

const std::array<double, 3> kW{0.2126, 0.7152, 0.0722};
const Vec3 kC(0, 1, 0);

Image uniform_map(const Layout& l, float v) {
  Image img(l.width(), l.height());
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < img.pixel_count(); ++k) img.plane(c)[k] = v;
  return img;
}

// The documented pinhole camera: the ray through image point (px, py) (pixel units).
Vec3 camera_ray(const RenderSettings& s, double px, double py) {
  const Vec3 cam = camera_position(s);
  const Vec3 f = (kC - cam).normalized();
  const Vec3 r = f.cross(Vec3(0, 1, 0)).normalized();
  const Vec3 u = r.cross(f);
  const double t = std::tan(s.fov_deg * kPi / 360);
  return (f + r * ((2 * px / s.width - 1) * t * s.width / s.height) + u * ((1 - 2 * py / s.height) * t)).normalized();
}

// Sphere hit distance along (o, d), or -1.
double hit_sphere(const Vec3& o, const Vec3& d) {
  const Vec3 oc = o - kC;
  const double b = oc.dot(d), c = oc.dot(oc) - 1, disc = b * b - c;
  if (disc < 0) return -1;
  const double t = -b - std::sqrt(disc);
  return t > 0 ? t : -1;
}

// Whether the whole pixel (its corners and centre) sees the sphere.
bool pixel_on_sphere(const RenderSettings& s, int x, int y) {
  const Vec3 cam = camera_position(s);
  for (double ox : {0.0, 0.5, 1.0})
    for (double oy : {0.0, 0.5, 1.0})
      if (hit_sphere(cam, camera_ray(s, x + ox, y + oy)) < 0) return false;
  return true;
}

// Mean and standard error of the green channel over the pixels wholly on the (first) sphere;
// the standard error includes the image's own spread across the sphere: conservative.
struct SphereMean {
  double mean = 0, se = 0;
  int n = 0;
};
SphereMean sphere_mean(const Image& img, const RenderSettings& s) {
  double sum = 0, sum2 = 0;
  SphereMean m;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (pixel_on_sphere(s, x, y)) {
        const double v = img.at(1, x, y);
        sum += v;
        sum2 += v * v;
        ++m.n;
      }
  if (m.n == 0) return m;
  m.mean = sum / m.n;
  m.se = std::sqrt(std::max(0.0, sum2 / m.n - m.mean * m.mean) / m.n);
  return m;
}

RenderSettings small(int w) {
  RenderSettings s;
  s.width = s.height = w;
  s.fov_deg = 25;
  s.distance = 5;
  s.threads = 2;
  return s;
}

TEST(Render, FurnaceLambertianSphereIsAlbedoTimesRadiance) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env = uniform_map(layout, 2.0f);
  // Depth 1 (direct light only) too: a convex sphere sees only the map, so one vertex, its light
  // samples and its BSDF sample to the map must already give ρ·L (both MIS strategies).
  for (int depth : {1, 5}) {
    for (SamplingMode mode : {SamplingMode::kMis, SamplingMode::kBsdf}) {
      RenderSettings s = small(48);
      s.spp = 256;
      s.ground = false;
      s.albedo = 0.5;
      s.max_depth = depth;
      s.sampling = mode;
      const Image img = Scene(env, layout, kW, {}, s).render();
      const SphereMean sm = sphere_mean(img, s);
      ASSERT_GT(sm.n, 500);
      const double sd = sm.se * std::sqrt(sm.n);  // the pixels' spread
      // ρ·L = 1. The pixels are independent estimates: their mean within 5 standard errors and
      // at most the required 0.5 %; each pixel within 6 sd of the pixel spread.
      EXPECT_NEAR(sm.mean, 1.0, std::min(5e-3, 5 * sm.se)) << "sd " << sd;
      EXPECT_LT(sd, 0.05);  // 256 spp: a few % per pixel
      for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
          if (pixel_on_sphere(s, x, y)) {
            EXPECT_NEAR(img.at(1, x, y), 1.0, 6 * sd + 1e-6) << x << "," << y;
          }
      // Background: the map itself.
      EXPECT_FLOAT_EQ(img.at(0, 0, 0), 2.0f);
    }
  }
}

TEST(Render, DirectionalLightFollowsTheCosineLaw) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env(32, 16);  // black
  const Vec3 d = Vec3(0.5, 0.6, -0.6).normalized();
  RenderSettings s = small(64);
  s.spp = 1;
  s.jitter = false;
  s.ground = false;
  s.albedo = 0.8;
  const double e = kPi;  // irradiance: radiance = ρ/π · E · cos = 0.8 cos
  const Image img = Scene(env, layout, kW, {{d, {e, e, e}}}, s).render();
  const Vec3 cam = camera_position(s);
  int checked = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Vec3 r = camera_ray(s, x + 0.5, y + 0.5);
      const double t = hit_sphere(cam, r);
      if (t < 0) {
        EXPECT_EQ(img.at(0, x, y), 0.0f);
        continue;
      }
      const Vec3 n = (cam + r * t - kC).normalized();
      const double want = 0.8 * std::max(0.0, n.dot(d));
      // Float output (6e-8) and the hit point's rounding: 1e-5 relative, far inside 0.5 %.
      EXPECT_NEAR(img.at(1, x, y), want, 1e-5 * want + 1e-6) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

// At 128² and at the required 512² (edge width ≤ 2 px): every pixel between lit and dark has the
// geometric shadow edge in it or in a neighbour.
class DeltaSunShadow : public ::testing::TestWithParam<int> {};

TEST_P(DeltaSunShadow, IsSharp) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env(32, 16);
  const Vec3 d = Vec3(0.4, 0.7, 0.3).normalized();  // shadow falls towards the camera's side
  RenderSettings s = small(GetParam());
  s.fov_deg = 50;
  s.camera_elevation_deg = 50;
  s.spp = GetParam() > 128 ? 4 : 16;
  s.max_depth = 1;  // direct light only: lit ground is exact, shadow exactly 0
  s.ground_albedo = 0.5;
  const Image img = Scene(env, layout, kW, {{d, {kPi, kPi, kPi}}}, s).render();
  const double lit = 0.5 * d.y;
  const Vec3 cam = camera_position(s);
  auto shadowed = [&](double px, double py, bool* ground) {
    const Vec3 r = camera_ray(s, px, py);
    *ground = hit_sphere(cam, r) < 0 && r.y < 0;
    if (!*ground) return false;
    const Vec3 q = cam + r * (-cam.y / r.y);
    return hit_sphere(q, d) > 0;
  };
  int edge = 0, mixed_total = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      int lit_n = 0, dark_n = 0;
      bool all_ground = true;
      for (int a = 0; a <= 4; ++a)
        for (int b = 0; b <= 4; ++b) {
          bool g;
          const bool sh = shadowed(x + a / 4.0, y + b / 4.0, &g);
          all_ground = all_ground && g;
          (sh ? dark_n : lit_n) += 1;
        }
      if (!all_ground) continue;
      const double v = img.at(1, x, y);
      if (dark_n == 0) {
        EXPECT_NEAR(v, lit, 1e-5) << x << "," << y;  // fully lit: exact
      } else if (lit_n == 0) {
        EXPECT_EQ(v, 0.0) << x << "," << y;  // fully in shadow
      } else {
        ++mixed_total;
      }
      if (v > 0.05 * lit && v < 0.95 * lit) {
        // Penumbra pixels exist only where the geometric edge crosses the pixel (within the 5×5
        // probe grid's reach: the pixel or its neighbour): the edge is at most 1-2 px wide.
        ++edge;
        bool near_edge = false;
        for (int a = -1; a <= 1 && !near_edge; ++a)
          for (int b = -1; b <= 1 && !near_edge; ++b) {
            int l = 0, k = 0;
            for (int u = 0; u <= 4; ++u)
              for (int w = 0; w <= 4; ++w) {
                bool g;
                (shadowed(x + a + u / 4.0, y + b + w / 4.0, &g) ? k : l) += 1;
              }
            near_edge = l > 0 && k > 0;
          }
        EXPECT_TRUE(near_edge) << x << "," << y;
      }
    }
  EXPECT_GT(mixed_total, 20);  // the scene does have a shadow edge in view
  EXPECT_GT(edge, 10);
}

INSTANTIATE_TEST_SUITE_P(Sizes, DeltaSunShadow, ::testing::Values(128, 512));

TEST(Render, DeterministicAndIndependentOfThreads) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  Image env = uniform_map(layout, 1.0f);
  env.at(0, 20, 3) = env.at(1, 20, 3) = env.at(2, 20, 3) = 500.0f;
  RenderSettings s = small(24);
  s.spp = 4;
  s.material = MaterialKind::kGgx;
  s.threads = 1;
  const Image a = Scene(env, layout, kW, {}, s).render();
  s.threads = 2;
  const Image b = Scene(env, layout, kW, {}, s).render();
  s.seed = 2;
  const Image c = Scene(env, layout, kW, {}, s).render();
  bool differs = false;
  for (int ch = 0; ch < 3; ++ch)
    for (std::size_t k = 0; k < a.pixel_count(); ++k) {
      ASSERT_EQ(a.plane(ch)[k], b.plane(ch)[k]);
      differs = differs || a.plane(ch)[k] != c.plane(ch)[k];
    }
  EXPECT_TRUE(differs);
}

// Irradiance at the sphere's top and on the far ground: the renderer's estimator against the
// exact band integral (PhotometryPass) plus E·max(0, n·d) of the lights.
TEST(Render, IrradianceMatchesPhotometryAndLights) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image env(64, 32);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) {
      Vec3 dir;
      layout.pixel_direction(i, j, &dir);
      const float v = static_cast<float>(1.0 + 2.0 * std::max(0.0, dir.y) + (i == 40 && j == 8 ? 3000.0 : 0.0));
      env.at(0, i, j) = v;
      env.at(1, i, j) = v * 0.9f;
      env.at(2, i, j) = v * 0.8f;
    }
  const Vec3 sun = Vec3(-0.3, 0.5, 0.2).normalized();
  // BSDF-only sampling finds the hot pixel with probability q = its cosine weight / π per sample:
  // its share f of the irradiance then has a relative standard error f / sqrt(n q).
  Image hot(64, 32);
  hot.at(0, 40, 8) = 3000.0f;
  hot.at(1, 40, 8) = 2700.0f;
  hot.at(2, 40, 8) = 2400.0f;
  const double hot_e = measure(hot, layout, kW, Vec3(0, 1, 0)).horizontal_up();
  const double q = layout.up_weight(40, 8) / kPi;
  for (double radius : {0.0, 2.0}) {
    for (SamplingMode mode : {SamplingMode::kMis, SamplingMode::kBsdf}) {
      RenderSettings s = small(8);
      s.sun_radius_deg = radius;
      s.sampling = mode;
      Scene scene(env, layout, kW, {{sun, {10.0, 9.0, 8.0}}}, s);
      const double want = measure(env, layout, kW, Vec3(0, 1, 0)).horizontal_up() +
                          (kW[0] * 10 + kW[1] * 9 + kW[2] * 8) * sun.y;
      for (const Vec3& p : {Vec3(0, 2, 0), Vec3(-100 * 0.3, 0, 100 * 0.2)}) {
        const auto e = scene.irradiance(p, Vec3(0, 1, 0), mode == SamplingMode::kMis ? 200000 : 500000, 5);
        const double got = kW[0] * e[0] + kW[1] * e[1] + kW[2] * e[2];
        // MIS: 1 %, the required --validate tolerance (its noise here is ~0.2 %). BSDF only: 4
        // standard errors of the hot pixel's share (about 4 % at 5e5 samples) plus 0.3 % for the rest.
        const double n = mode == SamplingMode::kMis ? 0 : 5e5;
        const double tol = mode == SamplingMode::kMis ? 0.01 : 4 * (hot_e / want) / std::sqrt(n * q) + 3e-3;
        EXPECT_NEAR(got, want, tol * want) << "radius " << radius << " mode " << int(mode) << " p.y " << p.y;
      }
      const auto le = scene.lights_irradiance(Vec3(0, 1, 0));
      EXPECT_NEAR(le[0], 10 * sun.y, 1e-9);
    }
  }
}

TEST(Render, MirrorSphereReflectsTheMap) {
  const Layout layout(LayoutKind::kLatLong, 64, 32);
  Image env(64, 32);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) {
      env.at(0, i, j) = static_cast<float>(i + 1);
      env.at(1, i, j) = static_cast<float>(j + 1);
      env.at(2, i, j) = 1.0f;
    }
  RenderSettings s = small(48);
  s.spp = 1;
  s.jitter = false;
  s.ground = false;
  s.material = MaterialKind::kMirror;
  s.albedo = 0.9;
  const Image img = Scene(env, layout, kW, {}, s).render();
  const Vec3 cam = camera_position(s);
  int checked = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Vec3 r = camera_ray(s, x + 0.5, y + 0.5);
      const double t = hit_sphere(cam, r);
      if (t < 0) continue;
      const Vec3 n = (cam + r * t - kC).normalized();
      const Vec3 refl = r - n * (2 * n.dot(r));
      double px, py;
      layout.image_point(refl, &px, &py);
      // Skip reflections within 1e-3 px of a pixel edge (the nearest pixel is ambiguous there).
      if (std::abs(px - std::round(px)) < 1e-3 || std::abs(py - std::round(py)) < 1e-3) continue;
      const int i = std::min(63, static_cast<int>(px)), j = std::min(31, static_cast<int>(py));
      EXPECT_FLOAT_EQ(img.at(0, x, y), 0.9f * env.at(0, i, j)) << x << "," << y;
      EXPECT_FLOAT_EQ(img.at(1, x, y), 0.9f * env.at(1, i, j)) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 500);
}

// GGX conductor and rough dielectric: map sampling + BSDF sampling (MIS) and BSDF sampling alone
// are two unbiased estimators of the same image; they agree only when the BSDF's sampling
// density (reflection, and refraction for the dielectric) is the one its pdf reports.
TEST(Render, MicrofacetEstimatorsAgree) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  Image env = uniform_map(layout, 1.0f);
  for (int i = 0; i < 32; ++i) env.at(0, i, 4) = env.at(1, i, 4) = env.at(2, i, 4) = 20.0f;  // a bright band
  for (MaterialKind kind : {MaterialKind::kGgx, MaterialKind::kDielectric})
    for (double rough : {0.15, 0.5}) {
      SphereMean m[2];
      for (int k = 0; k < 2; ++k) {
        RenderSettings s = small(32);
        s.spp = 64;
        s.ground = false;
        s.material = kind;
        s.roughness = rough;
        s.albedo = 0.9;
        s.max_depth = 16;  // paths through the dielectric
        s.sampling = k == 0 ? SamplingMode::kMis : SamplingMode::kBsdf;
        m[k] = sphere_mean(Scene(env, layout, kW, {}, s).render(), s);
      }
      // 4 combined standard errors.
      EXPECT_NEAR(m[0].mean, m[1].mean, 4 * std::hypot(m[0].se, m[1].se)) << "roughness " << rough;
      EXPECT_GT(m[0].mean, 0.5);  // F0 = 0.9 (conductor), clear glass: most of a map of ~1 comes through
    }
}

// A disk sun's penumbra on the ground: the rendered direct light against the visible fraction
// of the disk, computed here by a 100 × 100 midpoint rule over the cap and ray-sphere tests. A
// wide 1.5° disk at 96², and the real sun (0.27°) at the required 512², whose penumbra is a few
// pixels wide: its width is checked through the pixels' visible fractions and through the
// sum over the penumbra, which the per-pixel noise cannot hide.
struct PenumbraCase {
  double radius_deg;
  int size;
  int min_penumbra_pixels;  // how many pixels the geometry puts in the penumbra, at least
};
std::ostream& operator<<(std::ostream& os, const PenumbraCase& c) {
  return os << c.radius_deg << " deg at " << c.size << "^2";
}
class DiskSunPenumbra : public ::testing::TestWithParam<PenumbraCase> {};

TEST_P(DiskSunPenumbra, MatchesGeometry) {
  const PenumbraCase pc = GetParam();
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env(32, 16);
  const Vec3 d = Vec3(0.4, 0.7, 0.3).normalized();
  const double radius = pc.radius_deg * kPi / 180;
  RenderSettings s = small(pc.size);
  s.fov_deg = 50;
  s.camera_elevation_deg = 50;
  s.spp = 256;
  s.jitter = false;
  s.max_depth = 1;
  s.ground_albedo = 0.5;
  s.sun_radius_deg = pc.radius_deg;
  const Image img = Scene(env, layout, kW, {{d, {kPi, kPi, kPi}}}, s).render();
  const Vec3 cam = camera_position(s);
  const Vec3 a = d.cross(std::abs(d.x) > 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0)).normalized(), b = d.cross(a);
  const double lit_value = 0.5 * d.y;
  // The cosine's spread over the disk: ±tan r · |horizontal part of d| / d_y.
  const double cos_spread = std::tan(radius) * std::hypot(d.x, d.z) / d.y;
  int penumbra = 0;
  double sum_got = 0, sum_want = 0, var = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Vec3 r = camera_ray(s, x + 0.5, y + 0.5);
      if (hit_sphere(cam, r) >= 0 || r.y >= 0) continue;
      const Vec3 q = cam + r * (-cam.y / r.y);
      double vis = 0, all = 0;
      // Wholly lit or wholly shadowed when the sphere's angular edge is more than r from the
      // sun's centre: no need for the rule there.
      const Vec3 toc = kC - q;
      const double beta = std::acos(std::clamp(toc.normalized().dot(d), -1.0, 1.0)), alpha = std::asin(1 / toc.length());
      if (std::abs(beta - alpha) > 1.01 * radius) {
        const double lit = beta > alpha ? 1.0 : 0.0;
        EXPECT_NEAR(img.at(1, x, y), lit * lit_value, 5 * lit_value * cos_spread / 16) << x << "," << y;
        continue;
      }
      for (int u = 0; u < 100; ++u)
        for (int v = 0; v < 100; ++v) {
          const double z = 1 - (u + 0.5) / 100 * (1 - std::cos(radius)), rr = std::sqrt(1 - z * z);
          const double phi = 2 * kPi * (v + 0.5) / 100;
          const Vec3 w = a * (rr * std::cos(phi)) + b * (rr * std::sin(phi)) + d * z;
          all += w.y;
          if (hit_sphere(q, w) < 0) vis += w.y;
        }
      const double frac = vis / all;
      // ρ/π · L_disk · ∫ visible · cos dΩ, L_disk = E / (π sin² r), the rule uniform in Ω.
      const double omega = 2 * kPi * (1 - std::cos(radius));
      const double want = 0.5 / kPi * (1 / std::pow(std::sin(radius), 2)) * omega * vis / 1e4, got = img.at(1, x, y);
      // One disk sample per spp: binomial noise sqrt(f(1 − f)/256) of the lit value and the
      // cosine's spread / sqrt(256); 5 sd, plus 1e-3 for the midpoint rule's resolution of the edge.
      const double sd2 = lit_value * lit_value * (frac * (1 - frac) + cos_spread * cos_spread) / s.spp;
      EXPECT_NEAR(got, want, 5 * std::sqrt(sd2) + 1e-3 * lit_value) << x << "," << y;
      if (frac > 0.02 && frac < 0.98) {
        ++penumbra;
        sum_got += got;
        sum_want += want;
        var += sd2;
      }
    }
  EXPECT_GE(penumbra, pc.min_penumbra_pixels);  // a penumbra of the predicted width is in view
  // The whole penumbra's light: 5 sd of the sum, plus the midpoint rule's 1e-3 per pixel.
  EXPECT_NEAR(sum_got, sum_want, 5 * std::sqrt(var) + 1e-3 * lit_value * penumbra);
}

// 1.5° at 96²: 136 penumbra pixels; 0.27° at 512²: 694 (~3 px wide). A disk 1.3× too wide fails
// both the per-pixel and the sum checks.
INSTANTIATE_TEST_SUITE_P(Suns, DiskSunPenumbra,
                         ::testing::Values(PenumbraCase{1.5, 96, 100}, PenumbraCase{0.27, 512, 500}));

// Two more spheres (mirror and GGX) beside a Lambertian one, direct light only: the Lambertian
// sphere still follows the cosine law where the others neither hide it nor shadow it.
TEST(Render, ExtraSpheresStandBesideTheFirst) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env(32, 16);
  const Vec3 d = Vec3(-0.6, 0.5, -0.5).normalized();
  RenderSettings s = small(96);
  s.width = 192;
  s.fov_deg = 40;
  s.distance = 9;
  s.spp = 1;
  s.jitter = false;
  s.ground = false;
  s.max_depth = 1;
  s.extra_spheres = {{MaterialKind::kMirror, nullptr}, {MaterialKind::kGgx, nullptr}};
  const auto centres = sphere_centres(s);
  ASSERT_EQ(centres.size(), 3u);
  EXPECT_NEAR((centres[1] - centres[0]).length(), 2.5, 1e-12);
  const Image img = Scene(env, layout, kW, {{d, {kPi, kPi, kPi}}}, s).render();
  const Vec3 cam = camera_position(s);
  const Vec3 f = (camera_target(s) - cam).normalized(), r = f.cross(Vec3(0, 1, 0)).normalized(), u = r.cross(f);
  const double th = std::tan(s.fov_deg * kPi / 360);
  auto hit = [](const Vec3& o, const Vec3& dir, const Vec3& c) {
    const Vec3 oc = o - c;
    const double b = oc.dot(dir), cc = oc.dot(oc) - 1, disc = b * b - cc;
    if (disc < 0) return -1.0;
    const double t = -b - std::sqrt(disc);
    return t > 1e-9 ? t : -1.0;
  };
  int checked = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Vec3 ray = (f + r * ((2 * (x + 0.5) / s.width - 1) * th * 2) + u * ((1 - 2 * (y + 0.5) / s.height) * th)).normalized();
      const double t0 = hit(cam, ray, centres[0]);
      if (t0 < 0 || (hit(cam, ray, centres[1]) > 0 && hit(cam, ray, centres[1]) < t0) ||
          (hit(cam, ray, centres[2]) > 0 && hit(cam, ray, centres[2]) < t0))
        continue;
      const Vec3 p = cam + ray * t0, n = (p - centres[0]).normalized();
      const bool shadow = hit(p + n * 1e-6, d, centres[1]) > 0 || hit(p + n * 1e-6, d, centres[2]) > 0;
      const double want = shadow ? 0.0 : 0.8 * std::max(0.0, n.dot(d));
      EXPECT_NEAR(img.at(1, x, y), want, 1e-5 * want + 1e-6) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 300);
}

// Fresnel's equations against textbook values for glass (n = 1.5; Hecht, Optics, §4.6): 4 % at
// normal incidence; at 45°, R_s = 0.0920 and R_p = 0.0085; R_p = 0 at Brewster's angle
// atan(1.5); total reflection inside beyond the critical angle asin(1/1.5) = 41.81°. The values
// are given to 3-4 digits, hence the tolerances.
TEST(Render, FresnelDielectricMatchesTextbookValues) {
  EXPECT_NEAR(fresnel_dielectric(1.0, 1.0, 1.5), 0.04, 1e-12);
  EXPECT_NEAR(fresnel_dielectric(std::cos(kPi / 4), 1.0, 1.5), (0.0920 + 0.0085) / 2, 5e-5);
  const double brewster = std::atan(1.5);
  const double rs = std::sin(brewster - std::asin(std::sin(brewster) / 1.5)) /
                    std::sin(brewster + std::asin(std::sin(brewster) / 1.5));  // Fresnel's sine law
  EXPECT_NEAR(fresnel_dielectric(std::cos(brewster), 1.0, 1.5), rs * rs / 2, 1e-12);
  EXPECT_EQ(fresnel_dielectric(std::cos(42.0 * kPi / 180), 1.5, 1.0), 1.0);
  EXPECT_LT(fresnel_dielectric(std::cos(41.5 * kPi / 180), 1.5, 1.0), 1.0);
  // The same interface seen from either side reflects alike (Stokes' relations).
  const double ci = std::cos(0.6), ct = std::sqrt(1 - std::pow(std::sin(0.6) / 1.5, 2));
  EXPECT_NEAR(fresnel_dielectric(ci, 1.0, 1.5), fresnel_dielectric(ct, 1.5, 1.0), 1e-12);
}

// A clear (non-absorbing) sphere in a uniform map of radiance L looks exactly like the map: the
// furnace for a dielectric, which holds only if reflection, refraction, the (η_o/η_t)² radiance
// scaling inside, the sampling weights and total internal reflection all balance. Mean of the
// sphere's pixels, with MIS and BSDF-only sampling.
TEST(Render, FurnaceClearDielectricSphereIsInvisible) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env = uniform_map(layout, 2.0f);
  for (double rough : {0.002, 0.3})
    for (SamplingMode mode : {SamplingMode::kMis, SamplingMode::kBsdf}) {
      RenderSettings s = small(32);
      s.spp = 128;
      s.ground = false;
      s.material = MaterialKind::kDielectric;
      s.roughness = rough;
      s.max_depth = 64;  // paths trapped by total internal reflection end well before this
      s.sampling = mode;
      const SphereMean sm = sphere_mean(Scene(env, layout, kW, {}, s).render(), s);
      ASSERT_GT(sm.n, 200);
      const double mean = sm.mean, se = sm.se;
      // Nearly smooth (α = 0.002): L within 5 standard errors of the mean and 0.05 % (measured
      // 0.01 %). Rough: a single-scattering microfacet model loses the light that would scatter
      // again among the microfacets (Heitz et al. 2016), most of it inside the sphere where
      // facets tilted past the critical angle reflect below the surface (measured here: the
      // image is 0.74 L at α = 0.3); it must never gain energy.
      EXPECT_LE(mean, 2.0 + 5 * se) << "roughness " << rough;
      if (rough < 0.01) {
        EXPECT_NEAR(mean, 2.0, 5 * se + 1e-3) << "roughness " << rough;
      } else {
        EXPECT_GT(mean, 1.2) << "roughness " << rough;  // and the sphere is not black
      }
    }
}

// The noise claim with good map sampling: a sun left in the map renders about as
// cleanly as the same sun extracted as a delta light. A 0.5° sun (5·10⁴ × the sky) in a 512²
// map; the same map with the sun's pixels set to the sky and the sun a light of the irradiance
// they held. RMSE at 32 spp against each one's 512-spp reference: with light splitting the
// in-map sun stays within 1.5× of the extracted one (measured 1.02×: 0.0383 vs 0.0377), without
// it is 4.6× worse (0.175); and the two references agree (the same scene; measured 0.2 %).
TEST(Render, SplitMapMakesAnInMapSunAlmostAsCleanAsAnExtractedOne) {
  const Layout layout(LayoutKind::kLatLong, 512, 256);
  Image sky = uniform_map(layout, 1.0f), cut = uniform_map(layout, 1.0f);
  const Vec3 sun = Vec3(0.5, 0.6, 0.4).normalized();
  double e_sun = 0;  // Σ (L − 1) Ω over the sun's pixels: what the light carries
  double sx, sy;
  layout.image_point(sun, &sx, &sy);  // the pixel holding the sun's centre is always in it
  for (int j = 0; j < 256; ++j)
    for (int i = 0; i < 512; ++i) {
      Vec3 d;
      layout.pixel_direction(i, j, &d);
      if (d.dot(sun) < std::cos(0.25 * kPi / 180) && !(i == static_cast<int>(sx) && j == static_cast<int>(sy))) continue;
      for (int c = 0; c < 3; ++c) sky.at(c, i, j) = 5e4f;
      e_sun += (5e4 - 1) * layout.solid_angle(i, j);
    }
  const std::vector<RenderLight> lights{{sun, {e_sun, e_sun, e_sun}}};
  auto render = [&](const Image& env, const std::vector<RenderLight>& li, int spp, bool split, std::uint64_t seed) {
    RenderSettings s = small(48);
    s.camera_azimuth_deg = 200;  // the sphere's shadow in view
    s.camera_elevation_deg = 30;
    s.spp = spp;
    s.split_map = split;
    s.seed = seed;
    s.max_depth = 3;
    return Scene(env, layout, kW, li, s).render();
  };
  auto rmse = [](const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t k = 0; k < a.pixel_count(); ++k) sum += std::pow(a.plane(1)[k] - b.plane(1)[k], 2);
    return std::sqrt(sum / a.pixel_count());
  };
  auto mean = [](const Image& a) {
    double sum = 0;
    for (std::size_t k = 0; k < a.pixel_count(); ++k) sum += a.plane(1)[k];
    return sum / a.pixel_count();
  };
  const Image ref_in = render(sky, {}, 512, true, 99), ref_cut = render(cut, lights, 512, true, 99);
  const double in_split = rmse(render(sky, {}, 32, true, 1), ref_in);
  const double in_plain = rmse(render(sky, {}, 32, false, 1), ref_in);
  const double extracted = rmse(render(cut, lights, 32, true, 1), ref_cut);
  EXPECT_LT(in_split, 1.5 * extracted) << in_split << " vs " << extracted;
  EXPECT_GT(in_plain, 2 * in_split) << in_plain << " vs " << in_split;
  // The references' means: the sun's pixels were a 0.5° disc, the light a point at its centre,
  // which moves the shadow's edge by < 0.25°: 1 % of the image's mean.
  EXPECT_NEAR(mean(ref_in), mean(ref_cut), 0.01 * mean(ref_cut));
}

TEST(Render, BadSettingsAreUsageErrors) {
  const Layout layout(LayoutKind::kLatLong, 32, 16);
  const Image env(32, 16);
  RenderSettings s = small(8);
  s.spp = 0;
  EXPECT_THROW(Scene(env, layout, kW, {}, s), UsageError);
  s = small(8);
  s.camera_elevation_deg = -60;  // below the ground
  EXPECT_THROW(Scene(env, layout, kW, {}, s), UsageError);
  EXPECT_THROW(parse_material("velvet"), UsageError);
  EXPECT_EQ(parse_material("dielectric"), MaterialKind::kDielectric);
  s = small(8);
  s.ior = 1.0;  // index-matched: no interface
  EXPECT_THROW(Scene(env, layout, kW, {}, s), UsageError);
  s = small(8);
  s.extra_spheres.assign(3, SphereMaterial{});  // at most two extra
  EXPECT_THROW(Scene(env, layout, kW, {}, s), UsageError);
  s.extra_spheres.assign(1, SphereMaterial{MaterialKind::kTable, nullptr});  // a table kind needs its table
  EXPECT_THROW(Scene(env, layout, kW, {}, s), UsageError);
}

}  // namespace
}  // namespace probe
