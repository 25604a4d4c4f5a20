// Tabulated BRDFs in the coordinates of Valiev et al. §2: σ, the angle between the incident (light)
// direction and the normal; ϑ, the angle between the mirror direction of the incident one and
// the view direction; φ, the rotation of the view direction about the mirror direction, from the
// plane of incidence (0 towards the normal's side of the plane, growing towards n × incident).
// Values are the paper's BRDF, π × the radiometric one, so that L = (1/π) ∫ B (n·ω) I dω: a
// Lambertian surface of albedo ρ is B = ρ everywhere. RGB.
//
// File format "probe-brdf/1" (text, '#' starts a comment line):
//   probe-brdf/1
//   sigma_deg  S0 S1 ...    increasing, within [0, 90]
//   theta_deg  T0 T1 ...    increasing, within [0, 180]; any spacing (denser near the mirror)
//   phi_deg    P0 P1 ...    increasing, within [0, 360]
//   then |σ| · |ϑ| · |φ| lines "R G B", φ varying fastest, then ϑ, then σ.
// Evaluation is trilinear in (σ, ϑ, φ), clamped to the grid (φ wraps when the grid spans 0..360).
#pragma once

#include "probe/core/layout.h"

#include <array>
#include <string>
#include <vector>

namespace probe {

struct BrdfTable {
  std::vector<double> sigma_deg, theta_deg, phi_deg;
  std::vector<float> rgb;  // (σ, ϑ, φ) nesting, 3 values each
  std::array<double, 3> eval(double sigma_deg, double theta_deg, double phi_deg) const;
};

// Importance sampling of a table: per σ node, the part of B above its minimum (the lobe; the
// minimum is the diffuse floor) as a piecewise-constant distribution over the (ϑ, φ) cells
// around the mirror direction of the view, and with the floor's share the cosine. The density
// of the mixture is exact for any direction, so estimates stay unbiased wherever the lobe
// differs from the table (reciprocity is assumed only for efficiency). A Lambert table is pure
// cosine sampling.
class BrdfSampler {
 public:
  explicit BrdfSampler(const BrdfTable& table);
  // Probability of choosing the lobe at view angle σ_o (degrees).
  double lobe_probability(double sigma_o_deg) const;
  // wi from u1, u2 ∈ [0, 1) given normal n and view wo; false when it falls below the surface.
  bool sample(const Vec3& n, const Vec3& wo, double u1, double u2, Vec3* wi) const;
  // Solid-angle density of sample() for wi (the mixture of the lobe and the cosine).
  double pdf(const Vec3& n, const Vec3& wo, const Vec3& wi) const;

 private:
  struct Row {
    double lobe = 0;          // probability of the lobe
    std::vector<double> cdf;  // (|ϑ| − 1) × (|φ| − 1) cells, φ fastest, last = 1
  };
  std::size_t row_of(double sigma_deg) const;
  const BrdfTable& t_;
  std::vector<Row> rows_;
};

// The paper's coordinates of light direction wi and view direction wo at normal n (unit
// vectors, away from the surface), in degrees.
void brdf_coordinates(const Vec3& n, const Vec3& wi, const Vec3& wo, double* sigma_deg, double* theta_deg,
                      double* phi_deg);

// Throws DataError naming path: wrong header, grids not increasing or out of range, wrong count
// of values, negative or non-finite values.
BrdfTable parse_brdf_table(const std::string& text, const std::string& path);
// IoError 66 when unreadable.
BrdfTable read_brdf_table(const std::string& path);
std::string dump_brdf_table(const BrdfTable& t, const std::string& comment);

// The generator of the shipped tables. "lambert": B = albedo (must render as the analytic
// Lambert). "paint": a metallic-paint-like lobe, B = base + ks · exp(−ϑ² / (2 w²)) / (2 w²) with
// w = roughness (radians) and ks = 0.5 · albedo (about ks of the light goes into the lobe for
// small w), base = (0.30, 0.03, 0.03) · albedo (a red coat), on a ϑ grid that halves its step
// towards the mirror direction, at most w/4 out to 5w (the lobe keeps its energy when
// interpolated). Throws UsageError for another kind.
BrdfTable make_brdf_table(const std::string& kind, double albedo, double roughness);

}  // namespace probe
