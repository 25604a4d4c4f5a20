// Private to libprobe: the reference renderer's BSDFs (Lambert, mirror, GGX, rough dielectric
// and tabulated), each evaluated and importance-sampled, and the per-pixel random streams they
// draw from. render.cpp's integrator combines them.
#pragma once

#include "probe/core/layout.h"
#include "probe/core/math.h"
#include "probe/render/render.h"
#include "probe/render/render_brdf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace probe::render_detail {

using Rgb = std::array<double, 3>;

// splitmix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators", OOPSLA
// 2014) as a sequential generator: one independent stream per pixel, seeded from the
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

inline std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index) {
  Rng r(seed * 0xD1B54A32D192ED03ull ^ (index + 0x8CB92BA72F3D8DD7ull));
  r.next();
  return r.next();
}

// Orthonormal frame around n.
inline void frame(const Vec3& n, Vec3* t, Vec3* b) {
  const Vec3 a = std::abs(n.x) > 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  *t = n.cross(a).normalized();
  *b = n.cross(*t);
}

inline Vec3 reflect(const Vec3& v, const Vec3& n) { return n * (2 * n.dot(v)) - v; }  // v away from surface

inline Rgb grey(double v) { return {v, v, v}; }
inline bool positive(const Rgb& c) { return c[0] > 0 || c[1] > 0 || c[2] > 0; }

// One surface's BSDF: Lambert (albedo), mirror (reflectance albedo), GGX microfacet reflection
// (Walter, Marschner, Li & Torrance 2007, eqs. 33–34 for D and G1; Schlick's Fresnel with F0 =
// albedo), rough dielectric (index ior inside, 1 outside) or a tabulated BRDF.
struct Material {
  MaterialKind kind = MaterialKind::kLambert;
  double albedo = 0.8;
  double alpha = 0.3;
  double ior = 1.5;
  const BrdfTable* table = nullptr;
  const BrdfSampler* table_sampler = nullptr;

  bool delta() const { return kind == MaterialKind::kMirror; }

  // The GGX normal distribution D(h) at n·h = cos_h (1/sr).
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
  // Schlick's Fresnel approximation with F0 = albedo, at cosine c.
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
  void eval(const Vec3& n, const Vec3& wo, const Vec3& wi, bool inside, Rgb* f_cos, double* pdf) const;

  // Rough dielectric (Walter, Marschner, Li & Torrance 2007): reflection with the exact Fresnel
  // term, and refraction into the other medium with its (η_o / η_t)² radiance scaling; sampled
  // by D(h) (n·h), then reflect with probability F, else refract.
  void eval_dielectric(const Vec3& n, const Vec3& wo, const Vec3& wi, bool inside, double ci, double co, Rgb* f_cos,
                       double* pdf) const;

  // Samples wi; returns the weight f · |cos| / pdf (0: absorbed).
  Rgb sample(const Vec3& n, const Vec3& wo, bool inside, Rng& rng, Vec3* wi, double* pdf) const;
};

}  // namespace probe::render_detail
