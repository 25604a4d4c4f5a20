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

// Orthonormal frame (t, b, n) around unit n, right-handed, without a square root or a division
// by a small number (Duff, Burgess, Christensen, Hery, Kensler, Liani & Villemin, "Building an
// orthonormal basis, revisited", JCGT 6(1), 2017, listing 3).
inline void frame(const Vec3& n, Vec3* t, Vec3* b) {
  const double sign = std::copysign(1.0, n.z), a = -1 / (sign + n.z), c = n.x * n.y * a;
  *t = Vec3(1 + sign * n.x * n.x * a, sign * c, -sign * n.x);
  *b = Vec3(c, sign + n.y * n.y * a, -n.y);
}

// sin and cos of 2π u, u in [0, 1), without libm: the quadrant from 4u, then Taylor series to
// degree 15 / 16 about the quadrant's centre (|x| ≤ π/4: first omitted terms < 6e-17 relative,
// i.e. double rounding), in Horner form with the coefficients ±1/k! as constants (no
// division). Every direction sampler draws its azimuth through it.
inline void sincos_2pi(double u, double* sn, double* cs) {
  const double q4 = 4 * u;
  const int q = static_cast<int>(q4) & 3;
  const double x = (q4 - std::floor(q4) - 0.5) * (kPi / 2), x2 = x * x;  // θ = (q + ½) π/2 + x
  const double s =
      x + x * x2 *
              (-0.16666666666666666 +
               x2 * (0.008333333333333333 +
                     x2 * (-0.0001984126984126984 +
                           x2 * (2.7557319223985893e-06 +
                                 x2 * (-2.505210838544172e-08 + x2 * (1.6059043836821613e-10 + x2 * -7.647163731819816e-13))))));
  const double c =
      1 + x2 * (-0.5 +
                x2 * (0.041666666666666664 +
                      x2 * (-0.001388888888888889 +
                            x2 * (2.48015873015873e-05 +
                                  x2 * (-2.755731922398589e-07 +
                                        x2 * (2.08767569878681e-09 + x2 * (-1.1470745597729725e-11 + x2 * 4.779477332387385e-14)))))));
  // sin and cos of the quadrant's centre (q + ½) π/2: (±√½, ±√½).
  constexpr double h = 0.70710678118654752440;
  const double sa = (q == 0 || q == 1) ? h : -h, ca = (q == 0 || q == 3) ? h : -h;
  *sn = sa * c + ca * s;
  *cs = ca * c - sa * s;
}

// A cosine-distributed direction about unit n from (u1, u2) (Malley: the disk point at radius
// √u1, azimuth 2π u2, lifted to the hemisphere); its pdf is (n · d) / π = √(1 − u1) / π.
inline Vec3 cosine_direction(const Vec3& n, double u1, double u2) {
  Vec3 t, b;
  frame(n, &t, &b);
  double sn, cs;
  sincos_2pi(u2, &sn, &cs);
  const double r = std::sqrt(u1), z = std::sqrt(std::max(0.0, 1 - u1));
  return t * (r * cs) + b * (r * sn) + n * z;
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
    const double a2 = alpha * alpha;
    *cos_h = std::sqrt((1 - u1) / (1 + (a2 - 1) * u1));
    const double sin_h = std::sqrt(std::max(0.0, 1 - *cos_h * *cos_h));
    double sn, cs;
    sincos_2pi(u2, &sn, &cs);
    return t * (sin_h * cs) + b * (sin_h * sn) + n * *cos_h;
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
