// Reference renderer (render.h).
#include "probe/render/render.h"

#include "probe/core/error.h"
#include "probe/core/limits.h"
#include "probe/photometry/lights.h"
#include "probe/core/math.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

namespace probe {

namespace {

constexpr double kEps = 1e-7;
const Vec3 kCentre(0, 1, 0);

// splitmix64 as a sequential generator: one independent stream per pixel, seeded from the
// pixel index and the seed, so images do not depend on thread scheduling.
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index) {
  Rng r(seed * 0xD1B54A32D192ED03ull ^ (index + 0x8CB92BA72F3D8DD7ull));
  r.next();
  return r.next();
}

struct Hit {
  double t = 0;
  Vec3 p, n;
  int sphere = -1;  // index, or −1 for the ground
};

// Orthonormal frame around n.
void frame(const Vec3& n, Vec3* t, Vec3* b) {
  const Vec3 a = std::abs(n.x) > 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  *t = n.cross(a).normalized();
  *b = n.cross(*t);
}

Vec3 reflect(const Vec3& v, const Vec3& n) { return n * (2 * n.dot(v)) - v; }  // v away from surface

using Rgb = std::array<double, 3>;

Rgb grey(double v) { return {v, v, v}; }
bool positive(const Rgb& c) { return c[0] > 0 || c[1] > 0 || c[2] > 0; }

struct Material {
  MaterialKind kind = MaterialKind::kLambert;
  double albedo = 0.8;
  double alpha = 0.3;
  double ior = 1.5;
  const BrdfTable* table = nullptr;
  const BrdfSampler* table_sampler = nullptr;

  bool delta() const { return kind == MaterialKind::kMirror; }

  double ggx_d(double cos_h) const {
    const double a2 = alpha * alpha, c2 = cos_h * cos_h;
    const double den = c2 * (a2 - 1) + 1;
    return a2 / (kPi * den * den);
  }
  // Smith's masking of a direction at cosine c (> 0) to the normal.
  double ggx_g1(double c) const {
    const double a2 = alpha * alpha;
    return 2 * c / (c + std::sqrt(a2 + (1 - a2) * c * c));
  }
  double schlick(double c) const {
    const double m = 1 - std::clamp(c, 0.0, 1.0);
    return albedo + (1 - albedo) * m * m * m * m * m;
  }
  // A microfacet normal about n drawn from D(h) (n·h), the GGX importance sampling.
  Vec3 ggx_normal(const Vec3& n, double u1, double u2, double* cos_h) const {
    Vec3 t, b;
    frame(n, &t, &b);
    const double a2 = alpha * alpha, phi = 2 * kPi * u2;
    *cos_h = std::sqrt((1 - u1) / (1 + (a2 - 1) * u1));
    const double sin_h = std::sqrt(std::max(0.0, 1 - *cos_h * *cos_h));
    return t * (sin_h * std::cos(phi)) + b * (sin_h * std::sin(phi)) + n * *cos_h;
  }
  // The media of a dielectric: wo's (the sphere's when inside) and the other side's.
  void media(bool inside, double* eta_o, double* eta_t) const {
    *eta_o = inside ? ior : 1.0;
    *eta_t = inside ? 1.0 : ior;
  }

  // f · |cos θi| and the solid-angle pdf of sampling wi; n faces wo; wo, wi unit, away from the
  // surface; inside: wo is inside the sphere (dielectric only).
  void eval(const Vec3& n, const Vec3& wo, const Vec3& wi, bool inside, Rgb* f_cos, double* pdf) const {
    *f_cos = grey(0);
    *pdf = 0;
    const double ci = n.dot(wi), co = n.dot(wo);
    if (co <= 0) return;
    if (kind == MaterialKind::kDielectric) return eval_dielectric(n, wo, wi, inside, ci, co, f_cos, pdf);
    if (ci <= 0) return;
    if (kind == MaterialKind::kLambert) {
      *f_cos = grey(albedo / kPi * ci);
      *pdf = ci / kPi;
    } else if (kind == MaterialKind::kTable) {
      double sg, th, ph;
      brdf_coordinates(n, wi, wo, &sg, &th, &ph);
      const Rgb b = table->eval(sg, th, ph);
      for (int c = 0; c < 3; ++c) (*f_cos)[c] = b[c] / kPi * ci;
      *pdf = table_sampler->pdf(n, wo, wi);
    } else if (kind == MaterialKind::kGgx) {
      const Vec3 h = (wi + wo).normalized();
      const double ch = n.dot(h), oh = wo.dot(h);
      if (ch <= 0 || oh <= 0) return;
      const double d = ggx_d(ch);
      *f_cos = grey(schlick(wi.dot(h)) * d * ggx_g1(ci) * ggx_g1(co) / (4 * co));
      *pdf = d * ch / (4 * oh);
    }
  }

  // Rough dielectric (Walter, Marschner, Li & Torrance 2007): reflection with the exact Fresnel
  // term, and refraction into the other medium with its (η_o / η_t)² radiance scaling; sampled
  // by D(h) (n·h), then reflect with probability F, else refract.
  void eval_dielectric(const Vec3& n, const Vec3& wo, const Vec3& wi, bool inside, double ci, double co, Rgb* f_cos,
                       double* pdf) const {
    if (ci == 0) return;
    double eo, et;
    media(inside, &eo, &et);
    if (ci > 0) {
      const Vec3 h = (wi + wo).normalized();
      const double ch = n.dot(h), oh = wo.dot(h);
      if (ch <= 0 || oh <= 0) return;
      const double f = fresnel_dielectric(oh, eo, et), d = ggx_d(ch);
      *f_cos = grey(f * d * ggx_g1(ci) * ggx_g1(co) / (4 * co));
      *pdf = f * d * ch / (4 * oh);
      return;
    }
    Vec3 h = wo * eo + wi * et;  // the generalised half vector (Walter eq. 16), up to sign
    if (!(h.length() > 1e-12)) return;
    h.normalize();
    if (n.dot(h) < 0) h = -h;
    const double ch = n.dot(h), oh = wo.dot(h), ih = wi.dot(h);
    if (ch <= 0 || oh <= 0 || ih >= 0) return;  // each direction on its own side of the microfacet
    const double f = fresnel_dielectric(oh, eo, et), d = ggx_d(ch), g = ggx_g1(co) * ggx_g1(-ci);
    const double den = eo * oh + et * ih;
    if (!(den * den > 0)) return;
    *f_cos = grey(-ih * oh / co * eo * eo * (1 - f) * g * d / (den * den));
    *pdf = (1 - f) * d * ch * et * et * -ih / (den * den);  // D(h)(n·h) |dω_h / dω_i|
  }

  // Samples wi; returns the weight f · |cos| / pdf (0: absorbed).
  Rgb sample(const Vec3& n, const Vec3& wo, bool inside, Rng& rng, Vec3* wi, double* pdf) const {
    const double u1 = rng.uniform(), u2 = rng.uniform();
    *pdf = 0;
    if (kind == MaterialKind::kTable) {
      if (n.dot(wo) <= 0 || !table_sampler->sample(n, wo, u1, u2, wi)) return grey(0);
      Rgb fc;
      eval(n, wo, *wi, inside, &fc, pdf);
      if (!(*pdf > 0)) return grey(0);
      return {fc[0] / *pdf, fc[1] / *pdf, fc[2] / *pdf};
    }
    if (kind == MaterialKind::kLambert) {
      Vec3 t, b;
      frame(n, &t, &b);
      const double phi = 2 * kPi * u2;
      const double r = std::sqrt(u1), z = std::sqrt(std::max(0.0, 1 - u1));
      *wi = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * z;
      *pdf = z / kPi;
      if (!(z > 0) || n.dot(wo) <= 0) return grey(0);
      return grey(albedo);
    }
    if (kind == MaterialKind::kMirror) {
      *wi = reflect(wo, n);
      return grey(albedo);
    }
    double cos_h;
    const Vec3 h = ggx_normal(n, u1, u2, &cos_h);
    const double oh = wo.dot(h), co = n.dot(wo);
    if (oh <= 0 || co <= 0) return grey(0);
    if (kind == MaterialKind::kGgx) {
      *wi = reflect(wo, h);
      const double ci = n.dot(*wi);
      if (ci <= 0) return grey(0);
      *pdf = ggx_d(cos_h) * cos_h / (4 * oh);
      return grey(schlick(wi->dot(h)) * ggx_g1(ci) * ggx_g1(co) * oh / (co * cos_h));
    }
    double eo, et;
    media(inside, &eo, &et);
    const double f = fresnel_dielectric(oh, eo, et);
    if (rng.uniform() < f) {
      *wi = reflect(wo, h);
      const double ci = n.dot(*wi);
      if (ci <= 0) return grey(0);
      *pdf = f * ggx_d(cos_h) * cos_h / (4 * oh);
      return grey(ggx_g1(ci) * ggx_g1(co) * oh / (co * cos_h));
    }
    const double eta = eo / et, cos_t = std::sqrt(std::max(0.0, 1 - eta * eta * (1 - oh * oh)));
    *wi = (h * (eta * oh - cos_t) - wo * eta).normalized();
    const double ci = n.dot(*wi), ih = wi->dot(h);
    if (ci >= 0 || ih >= 0) return grey(0);
    const double den = eo * oh + et * ih;
    *pdf = (1 - f) * ggx_d(cos_h) * cos_h * et * et * -ih / (den * den);
    return grey(ggx_g1(co) * ggx_g1(-ci) * oh * eo * eo / (co * cos_h * et * et));
  }
};

// A light's disk (radius > 0): cos r, its solid angle, and L_disk / E = 1 / (π sin² r).
struct Cone {
  double cos_r = 1, omega = 0, scale = 0;
};

}  // namespace

MaterialKind parse_material(const std::string& name) {
  if (name == "lambert") return MaterialKind::kLambert;
  if (name == "mirror") return MaterialKind::kMirror;
  if (name == "ggx") return MaterialKind::kGgx;
  if (name == "dielectric") return MaterialKind::kDielectric;
  throw UsageError("unknown material \"" + name + "\" (lambert, mirror, ggx, dielectric)");
}

double fresnel_dielectric(double cos_i, double eta_i, double eta_t) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin_t2 = (eta_i / eta_t) * (eta_i / eta_t) * (1 - cos_i * cos_i);
  if (sin_t2 >= 1) return 1;
  const double cos_t = std::sqrt(1 - sin_t2);
  const double rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
  const double rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
  return (rs * rs + rp * rp) / 2;
}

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

  Impl(const Image& e, const Layout& l, const std::array<double, 3>& w, std::vector<RenderLight> li,
       const RenderSettings& st)
      : env(e),
        layout(l),
        sampler(e, l, w, st.split_map && st.sampling == SamplingMode::kMis ? bright_threshold(e, l, w) : HUGE_VAL),
        lights(std::move(li)),
        s(st) {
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
    for (const RenderLight& l : lights) {
      Cone c;
      const double r = (s.sun_radius_deg > 0 ? s.sun_radius_deg : l.radius_deg) * kPi / 180;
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
            const double phi = 2 * kPi * rng.uniform();
            d = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + l.direction * z;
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
    double x, y;
    layout.image_point(d, &x, &y);
    const auto le = at_point(x, y);
    double w = 1;
    if (!delta && s.sampling == SamplingMode::kMis && sampler.usable()) {
      const double pl = sampler.pdf_at(x, y);
      w = pb * pb / (pb * pb + pl * pl);
    }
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
  std::atomic<int> next_row{0}, done{0};
  std::mutex mu;
  auto work = [&] {
    for (int y; (y = next_row.fetch_add(1)) < s.height;) {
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
    }
  };
  int nt = s.threads > 0 ? s.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  nt = std::min(nt, s.height);
  std::vector<std::thread> pool;
  for (int t = 1; t < nt; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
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
