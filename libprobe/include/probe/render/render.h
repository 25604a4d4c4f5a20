// Reference renderer: a sphere of radius 1 resting on the ground plane y = 0 (centre
// (0, 1, 0)), a pinhole camera aimed at the centre, lit by a probe (any layout, nearest-pixel
// lookup) and directional lights. Monte Carlo path tracing with next-event estimation; the
// environment is sampled by EnvSampler and by the BSDF, combined by the power heuristic (MIS).
// Values are in the probe's pixel units: luminance follows its nits per unit.
#pragma once

#include "probe/render/env_sampling.h"
#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/render/render_brdf.h"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace probe {

enum class MaterialKind { kLambert, kMirror, kGgx, kDielectric, kTable };
// Names lambert, mirror, ggx, dielectric (table:FILE is parsed by the caller); throws UsageError
// listing them.
MaterialKind parse_material(const std::string& name);

enum class SamplingMode { kMis, kBsdf };  // names mis, bsdf

struct RenderLight {
  Vec3 direction;                    // unit, towards the light
  std::array<double, 3> irradiance;  // RGB irradiance at normal incidence (pixel units × sr)
  double radius_deg = 0;             // 0: a delta light; > 0: a uniform disk of this angular radius
};

struct SphereMaterial {
  MaterialKind kind = MaterialKind::kLambert;
  std::shared_ptr<const BrdfTable> table;  // kTable
};

struct RenderSettings {
  int width = 512, height = 512;
  int spp = 64;
  int max_depth = 5;                 // path vertices after the camera (1 = direct light only)
  double fov_deg = 30;               // vertical field of view
  double distance = 6;               // camera to sphere centre, in sphere radii
  double camera_elevation_deg = 15;
  double camera_azimuth_deg = 0;     // map azimuth of the camera seen from the sphere
  MaterialKind material = MaterialKind::kLambert;
  double albedo = 0.8;               // sphere: Lambert albedo, mirror / GGX reflectance (F0)
  double roughness = 0.3;            // GGX alpha (ggx, dielectric)
  double ior = 1.5;                  // dielectric: refractive index of the sphere (outside: 1)
  std::shared_ptr<const BrdfTable> table;  // kTable: sampled by BrdfSampler
  // Up to two more spheres (same albedo and roughness), side by side to the camera's right of the
  // first, centres 2.5 radii apart on the ground; the camera then aims at the group's centre.
  std::vector<SphereMaterial> extra_spheres;
  bool ground = true;
  double ground_albedo = 0.18;
  double sun_radius_deg = 0;         // > 0: every light a uniform disk of this radius (else its own)
  SamplingMode sampling = SamplingMode::kMis;
  // mis: sample a map whose light comes mostly from a few bright pixels (a sun left in it) as
  // two parts, the bright pixels and the rest, one sample each (light splitting, env_sampling.h).
  bool split_map = true;
  std::uint64_t seed = 1;
  int threads = 0;                   // 0: one per core
  bool jitter = true;                // false: every sample through the pixel centre (tests)
};

// Unpolarised Fresnel reflectance of a smooth interface from index eta_i to eta_t, cos_i the
// cosine of the angle of incidence (in [0, 1]); 1 under total internal reflection.
double fresnel_dielectric(double cos_i, double eta_i, double eta_t);

// Checks ranges; throws UsageError naming the option (--spp, --fov-deg, ...).
void check_settings(const RenderSettings& s);

class Scene {
 public:
  // env and layout must outlive the scene. weights: RGB → luminance (for the env sampler).
  Scene(const Image& env, const Layout& layout, const std::array<double, 3>& weights,
        std::vector<RenderLight> lights, const RenderSettings& settings);
  ~Scene();

  // The image, row 0 at the top. progress(rows_done, rows_total) is called from worker threads
  // (serialised); may be empty.
  Image render(const std::function<void(int, int)>& progress = {}) const;

  // Monte Carlo irradiance (RGB, pixel units) at point p with normal n, from n_samples
  // estimates of the same light transport as render() (NEE + MIS, bounces up to max_depth).
  std::array<double, 3> irradiance(const Vec3& p, const Vec3& n, long n_samples, std::uint64_t seed) const;

  // Exact irradiance of the lights alone at normal n (no occlusion): Σ E · max(0, n·d), with
  // disks integrated exactly over their cap where they straddle the horizon (numerically).
  std::array<double, 3> lights_irradiance(const Vec3& n) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Centres of the spheres: (0, 1, 0), then 2.5 k radii along the camera's horizontal right.
std::vector<Vec3> sphere_centres(const RenderSettings& s);
// The camera's aim: the mean of the sphere centres ((0, 1, 0) for one sphere).
Vec3 camera_target(const RenderSettings& s);
// Camera position for the settings (the sphere centre is (0, 1, 0)): target +
// distance · direction_from_deg(azimuth, elevation). The camera looks at the target; right =
// forward × +Y (normalised; +X when looking straight down or up), up = right × forward. Pixel
// (x, y) plus offset (ox, oy) ∈ [0, 1)² (½, ½ without jitter) looks along forward +
// right · (2(x+ox)/W − 1) · tan(fov/2) · W/H + up · (1 − 2(y+oy)/H) · tan(fov/2).
Vec3 camera_position(const RenderSettings& s);

}  // namespace probe
