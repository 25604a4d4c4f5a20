// Reference renderer (render.h).
#include "probe/render/render.h"

#include "probe/core/error.h"
#include "probe/core/limits.h"
#include "probe/core/math.h"
#include "probe/photometry/lights.h"

#include "core/parallel.h"
#include "render/latlong_lookup.h"
#include "render/materials.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace probe {

namespace {

using namespace render_detail;

constexpr double kEps = 1e-7;
const Vec3 kCentre(0, 1, 0);

struct Hit {
  double t = 0;
  Vec3 p, n;
  int sphere = -1;  // index, or −1 for the ground
};

// A light's disk (radius > 0): cos r, its solid angle, and L_disk / E = 1 / (π sin² r).
struct Cone {
  double cos_r = 1, omega = 0, scale = 0;
};

}  // namespace

void check_settings(const RenderSettings& s) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw UsageError(what);
  };
  need(s.width > 0 && s.height > 0 && s.width <= 65536 && s.height <= 65536, "--width and --height must be 1 to 65536");
  const std::string too_big = pixel_limit_problem(s.width, s.height);
  need(too_big.empty(), "--width and --height: " + too_big);
  need(s.spp > 0, "--spp must be positive");
  need(s.max_depth >= 1, "--max-depth must be at least 1");
  need(s.fov_deg > 0 && s.fov_deg < 180, "--fov-deg must be in (0, 180)");
  need(s.distance > 1, "--distance must exceed the sphere's radius 1");
  need(std::abs(s.camera_elevation_deg) <= 90, "--camera-elevation-deg must be in [-90, 90]");
  need(s.albedo >= 0 && s.albedo <= 1, "--albedo must be in [0, 1]");
  need(s.ground_albedo >= 0 && s.ground_albedo <= 1, "--ground-albedo must be in [0, 1]");
  need(s.roughness > 0 && s.roughness <= 1, "--roughness must be in (0, 1]");
  need(s.ior > 1 && s.ior <= 4, "--ior must be in (1, 4]");
  need(s.sun_radius_deg >= 0 && s.sun_radius_deg < 45, "--sun-radius-deg must be in [0, 45)");
  need(s.threads >= 0, "--threads must be >= 0");
  need(s.material != MaterialKind::kTable || s.table, "--material table: no table given");
  need(s.extra_spheres.size() <= 2, "at most two extra spheres");
  for (const SphereMaterial& m : s.extra_spheres) need(m.kind != MaterialKind::kTable || m.table, "extra sphere: no table given");
  for (const Vec3& centre : sphere_centres(s))
    need((camera_position(s) - centre).length() > 1.0 + 1e-9, "the camera is inside a sphere: increase --distance");
  if (s.ground) {
    const Vec3 c = camera_position(s);
    need(c.y > 0, "the camera is below the ground: raise --camera-elevation-deg or use --no-ground");
  }
}

std::vector<Vec3> sphere_centres(const RenderSettings& s) {
  const double az = s.camera_azimuth_deg * kPi / 180;
  const Vec3 right(-std::cos(az), 0, -std::sin(az));  // forward × +Y for a camera at this azimuth
  std::vector<Vec3> c{kCentre};
  for (std::size_t k = 1; k <= s.extra_spheres.size(); ++k) c.push_back(kCentre + right * (2.5 * k));
  return c;
}

Vec3 camera_target(const RenderSettings& s) {
  Vec3 t(0, 0, 0);
  const auto c = sphere_centres(s);
  for (const Vec3& v : c) t += v;
  return t / static_cast<double>(c.size());
}

Vec3 camera_position(const RenderSettings& s) {
  return camera_target(s) + direction_from_deg(s.camera_azimuth_deg, s.camera_elevation_deg) * s.distance;
}

struct Scene::Impl {
  const Image& env;
  const Layout& layout;
  EnvSampler sampler;
  std::vector<RenderLight> lights;
  RenderSettings s;
  Material ground_mat;
  std::vector<Vec3> centres;
  std::vector<Material> mats;  // one per sphere
  std::vector<std::unique_ptr<BrdfSampler>> table_samplers;
  std::vector<Cone> cones;  // one per light
  bool latlong;
  LatLongLookup latlong_lookup;

  Impl(const Image& e, const Layout& l, const std::array<double, 3>& w, std::vector<RenderLight> li,
       const RenderSettings& st)
      : env(e),
        layout(l),
        sampler(e, l, w, st.split_map && st.sampling == SamplingMode::kMis ? bright_threshold(e, l, w) : HUGE_VAL,
                st.threads),
        lights(std::move(li)),
        s(st),
        latlong(l.kind() == LayoutKind::kLatLong),
        latlong_lookup(l) {
    centres = sphere_centres(s);
    std::vector<SphereMaterial> kinds{{s.material, s.table}};
    kinds.insert(kinds.end(), s.extra_spheres.begin(), s.extra_spheres.end());
    for (const SphereMaterial& k : kinds) {
      Material m;
      m.kind = k.kind;
      m.albedo = s.albedo;
      m.alpha = s.roughness;
      m.ior = s.ior;
      if (k.kind == MaterialKind::kTable) {
        m.table = k.table.get();
        table_samplers.push_back(std::make_unique<BrdfSampler>(*k.table));
        m.table_sampler = table_samplers.back().get();
      }
      mats.push_back(m);
    }
    ground_mat.kind = MaterialKind::kLambert;
    ground_mat.albedo = s.ground_albedo;
    for (const RenderLight& light : lights) {
      Cone c;
      const double r = (s.sun_radius_deg > 0 ? s.sun_radius_deg : light.radius_deg) * kPi / 180;
      if (r > 0) {
        c.cos_r = std::cos(r);
        c.omega = 2 * kPi * (1 - c.cos_r);
        c.scale = 1 / (kPi * std::sin(r) * std::sin(r));
      }
      cones.push_back(c);
    }
  }

  std::array<double, 3> pixel(int i, int j) const { return {env.at(0, i, j), env.at(1, i, j), env.at(2, i, j)}; }
  // Nearest pixel of image point (x, y).
  std::array<double, 3> at_point(double x, double y) const {
    return pixel(std::clamp(static_cast<int>(x), 0, layout.width() - 1),
                 std::clamp(static_cast<int>(y), 0, layout.height() - 1));
  }

  bool intersect(const Vec3& o, const Vec3& d, Hit* h) const {
    bool found = false;
    h->t = 1e300;
    for (std::size_t k = 0; k < centres.size(); ++k) {
      const Vec3 oc = o - centres[k];
      const double b = oc.dot(d), c = oc.dot(oc) - 1, disc = b * b - c;
      if (disc < 0) continue;
      const double sq = std::sqrt(disc);
      double t = -b - sq;
      if (t <= kEps) t = -b + sq;
      if (t > kEps && t < h->t) {
        h->t = t;
        h->sphere = static_cast<int>(k);
        found = true;
      }
    }
    if (s.ground && d.y < 0) {
      const double t = -o.y / d.y;
      if (t > kEps && t < h->t) {
        h->t = t;
        h->sphere = -1;
        found = true;
      }
    }
    if (!found) return false;
    h->p = o + d * h->t;
    if (h->sphere >= 0) h->n = (h->p - centres[h->sphere]).normalized();
    else { h->n = Vec3(0, 1, 0); h->p.y = 0; }
    return true;
  }

  const Material* material(const Hit& h) const { return h.sphere >= 0 ? &mats[h.sphere] : &ground_mat; }

  bool occluded(const Vec3& o, const Vec3& d) const {
    if (s.ground && d.y < 0) return true;
    for (const Vec3& centre : centres) {
      const Vec3 oc = o - centre;
      const double b = oc.dot(d), c = oc.dot(oc) - 1, disc = b * b - c;
      if (disc < 0) continue;
      const double sq = std::sqrt(disc);
      if (-b + sq > kEps && (-b - sq > kEps || c < 0)) return true;
    }
    return false;
  }

  // Radiance along a path that starts at surface point hit seen from wo with material m and
  // throughput beta; adds into L. From the camera, start with the first hit.
  void shade(Hit hit, Vec3 wo, const Material* m, Rgb beta, Rng& rng, std::array<double, 3>& L) const {
    const bool mis = s.sampling == SamplingMode::kMis && sampler.usable();
    for (int depth = 0;; ++depth) {
      const bool inside = hit.n.dot(wo) < 0;  // hit.n is the outward normal
      const Vec3 n = inside ? -hit.n : hit.n;
      const Vec3 off = n * (kEps * 10 * (1 + hit.p.length()));
      // Rays leave from the side of the surface they go to (a refracted one from the far side).
      auto origin = [&](const Vec3& d) { return d.dot(n) >= 0 ? hit.p + off : hit.p - off; };
      if (!m->delta()) {
        // Next-event estimation: the lights, then the map.
        for (std::size_t k = 0; k < lights.size(); ++k) {
          const RenderLight& l = lights[k];
          const Cone& cone = cones[k];
          Vec3 d = l.direction;
          double scale = 1;
          if (cone.scale > 0) {
            Vec3 t, b;
            frame(l.direction, &t, &b);
            const double z = 1 - rng.uniform() * (1 - cone.cos_r), r = std::sqrt(std::max(0.0, 1 - z * z));
            double sn, cs;
            sincos_2pi(rng.uniform(), &sn, &cs);
            d = t * (r * cs) + b * (r * sn) + l.direction * z;
            scale = cone.scale * cone.omega;  // L_disk / pdf
          }
          Rgb fc;
          double pb;
          m->eval(n, wo, d, inside, &fc, &pb);
          if (!positive(fc) || occluded(origin(d), d)) continue;
          for (int c = 0; c < 3; ++c) L[c] += beta[c] * fc[c] * scale * l.irradiance[c];
        }
        // One sample of each part of the map (light splitting, env_sampling.h).
        for (int part = 0; mis && part < sampler.parts(); ++part) {
          EnvSample e;
          const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform(), u4 = rng.uniform();
          if (part == 0 ? sampler.sample(u1, u2, u3, u4, &e) : sampler.sample_bright(u1, u2, u3, u4, &e)) {
            Rgb fc;
            double pb;
            m->eval(n, wo, e.direction, inside, &fc, &pb);
            if (positive(fc) && !occluded(origin(e.direction), e.direction)) {
              const double w = e.pdf * e.pdf / (e.pdf * e.pdf + pb * pb);
              const auto le = pixel(e.x, e.y);  // the pixel whose probability e.pdf is
              for (int c = 0; c < 3; ++c) L[c] += beta[c] * fc[c] * le[c] * w / e.pdf;
            }
          }
        }
      }
      // The BSDF sample, also at the last vertex: its escape to the map is the BSDF strategy's
      // share of the map's light (MIS), which NEE's weight left out; only the bounce stops there.
      Vec3 wi;
      double pb = 0;
      const Rgb weight = m->sample(n, wo, inside, rng, &wi, &pb);
      if (!positive(weight)) return;
      for (int c = 0; c < 3; ++c) beta[c] *= weight[c];
      Hit next;
      if (!intersect(origin(wi), wi, &next)) {
        escape(wi, m->delta(), pb, beta, L);
        return;
      }
      if (depth + 1 >= s.max_depth) return;
      hit = next;
      wo = -wi;
      m = material(hit);
    }
  }

  // A ray leaving the scene: the map (MIS-weighted against its NEE) and, for camera and mirror
  // rays, the disk lights (which NEE handles for every other material).
  void escape(const Vec3& d, bool delta, double pb, const Rgb& beta, std::array<double, 3>& L) const {
    std::array<double, 3> le;
    double pl = 0;
    const bool weigh = !delta && s.sampling == SamplingMode::kMis && sampler.usable();
    if (latlong) {
      int i, j;
      latlong_lookup.pixel(d, &i, &j);
      le = pixel(i, j);
      if (weigh) pl = sampler.latlong_pdf(i, j);
    } else {
      double x, y;
      layout.image_point(d, &x, &y);
      le = at_point(x, y);
      if (weigh) pl = sampler.pdf_at(x, y);
    }
    double w = 1;
    if (weigh) w = pb * pb / (pb * pb + pl * pl);
    for (int c = 0; c < 3; ++c) L[c] += beta[c] * w * le[c];
    if (delta)
      for (std::size_t k = 0; k < lights.size(); ++k)
        if (cones[k].scale > 0 && d.dot(lights[k].direction) >= cones[k].cos_r)
          for (int c = 0; c < 3; ++c) L[c] += beta[c] * cones[k].scale * lights[k].irradiance[c];
  }

  std::array<double, 3> camera_sample(const Vec3& origin, const Vec3& dir, Rng& rng) const {
    std::array<double, 3> L{0, 0, 0};
    Hit h;
    if (!intersect(origin, dir, &h)) {
      escape(dir, true, 0, grey(1), L);
      return L;
    }
    shade(h, -dir, material(h), grey(1), rng, L);
    return L;
  }
};

Scene::Scene(const Image& env, const Layout& layout, const std::array<double, 3>& weights,
             std::vector<RenderLight> lights, const RenderSettings& settings) {
  check_settings(settings);
  for (RenderLight& l : lights) {
    if (!(l.direction.length() > 0)) throw DataError("", "a light has a zero direction");
    if (!(l.radius_deg >= 0 && l.radius_deg < 45)) throw DataError("", "a light's angular radius is not in [0, 45) degrees");
    l.direction.normalize();
  }
  impl_ = std::make_unique<Impl>(env, layout, weights, std::move(lights), settings);
}

Scene::~Scene() = default;

Image Scene::render(const std::function<void(int, int)>& progress) const {
  const RenderSettings& s = impl_->s;
  Image out(s.width, s.height);
  const Vec3 cam = camera_position(s);
  const Vec3 fwd = (camera_target(s) - cam).normalized();
  Vec3 right = fwd.cross(Vec3(0, 1, 0));
  right = right.length() < 1e-9 ? Vec3(1, 0, 0) : right.normalized();
  const Vec3 up = right.cross(fwd);
  const double th = std::tan(s.fov_deg * kPi / 360), aspect = static_cast<double>(s.width) / s.height;
  std::atomic<int> done{0};
  std::mutex mu;
  // Why one row at a time: a row's cost varies with what it sees (sphere, ground or sky).
  parallel_for(s.height, 1, s.threads, [&](int y, int) {
    for (int x = 0; x < s.width; ++x) {
      Rng rng(mix_seed(s.seed, static_cast<std::uint64_t>(y) * s.width + x));
      std::array<double, 3> sum{0, 0, 0};
      for (int k = 0; k < s.spp; ++k) {
        const double ox = s.jitter ? rng.uniform() : 0.5, oy = s.jitter ? rng.uniform() : 0.5;
        const double sx = (2 * (x + ox) / s.width - 1) * th * aspect, sy = (1 - 2 * (y + oy) / s.height) * th;
        const Vec3 d = (fwd + right * sx + up * sy).normalized();
        const auto L = impl_->camera_sample(cam, d, rng);
        for (int c = 0; c < 3; ++c) sum[c] += L[c];
      }
      for (int c = 0; c < 3; ++c) out.at(c, x, y) = static_cast<float>(sum[c] / s.spp);
    }
    const int dn = done.fetch_add(1) + 1;
    if (progress) {
      std::lock_guard<std::mutex> lock(mu);
      progress(dn, s.height);
    }
  });
  return out;
}

std::array<double, 3> Scene::irradiance(const Vec3& p, const Vec3& n, long n_samples, std::uint64_t seed) const {
  // A white Lambertian (ρ = 1) at p has radiance E / π: the renderer's own estimator, times π.
  Material white;
  white.kind = MaterialKind::kLambert;
  white.albedo = 1;
  Hit h;
  h.p = p;
  h.n = n.normalized();
  std::array<double, 3> sum{0, 0, 0};
  for (long k = 0; k < n_samples; ++k) {
    Rng rng(mix_seed(seed, static_cast<std::uint64_t>(k)));
    std::array<double, 3> L{0, 0, 0};
    impl_->shade(h, h.n, &white, grey(1), rng, L);
    for (int c = 0; c < 3; ++c) sum[c] += L[c];
  }
  for (double& v : sum) v *= kPi / n_samples;
  return sum;
}

std::array<double, 3> Scene::lights_irradiance(const Vec3& normal) const {
  const Vec3 n = normal.normalized();
  std::array<double, 3> e{0, 0, 0};
  for (std::size_t k = 0; k < impl_->lights.size(); ++k) {
    const RenderLight& l = impl_->lights[k];
    const Cone& cone = impl_->cones[k];
    double f;
    const double sin_r = std::sqrt(std::max(0.0, 1 - cone.cos_r * cone.cos_r));
    if (cone.scale == 0 || n.dot(l.direction) >= sin_r || n.dot(l.direction) <= -sin_r) {
      // Delta light, or a cap wholly on one side of the horizon: ∫ cos over it = π sin² r (n·d).
      f = std::max(0.0, n.dot(l.direction));
    } else {
      // Cap straddling the horizon: midpoint rule over (cos θ, φ) of the cap, uniform in Ω.
      Vec3 t, b;
      frame(l.direction, &t, &b);
      const int nz = 400, np = 400;
      double acc = 0;
      for (int a = 0; a < nz; ++a)
        for (int q = 0; q < np; ++q) {
          const double z = 1 - (a + 0.5) / nz * (1 - cone.cos_r), r = std::sqrt(1 - z * z);
          const double phi = 2 * kPi * (q + 0.5) / np;
          const Vec3 d = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + l.direction * z;
          acc += std::max(0.0, n.dot(d));
        }
      f = acc / (nz * np) * cone.omega * cone.scale;  // mean cos × Ω × L_disk / E
    }
    for (int c = 0; c < 3; ++c) e[c] += l.irradiance[c] * f;
  }
  return e;
}

}  // namespace probe
