// Acceptance tests of bright-source extraction (Valiev et al. §2): round trips through probe-sky's
// renderer, whose sun disk carries exactly E_dn (sky_render.h), so every number here is checked
// against the truth the scene was built with, never against the extractor's own output.
#include "probe/sun/extract.h"

#include "probe/colour/colorspace.h"
#include "probe/sky/daylight.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/photometry/range.h"
#include "probe/sky/sky_model.h"
#include "probe/sky/sky_render.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace probe {
namespace {

constexpr double kK = 179.0;                       // nits per unit of the renders
constexpr double kSunRadiusRad = 0.2665 * kDeg;    // the render's default sun (0.533° / 2)
const std::array<double, 3> kW = luminance_weights(Chromaticities{});  // Rec.709, as render_sky

// The required bounds.
constexpr double kIlluminanceTol = 0.005;  // sun illuminance vs E_dn, unclipped suns
constexpr double kEnergyTol = 0.001;       // original = cut map + lights, on each normal
constexpr double kReinsertTol = 0.002;     // original = cut map + lights re-rendered as disks

const Vec3 kAxes[6] = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0),
                       Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
const char* const kAxisNames[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b)) / kDeg;
}

// A probe-sky scene: a CIE sky scaled to the IES RP-21 clear day at the sun's elevation (sky
// horizontal illuminance, and E_dn for the disk), so suns and skies stand in realistic ratios
// from 3° (E_dn 2.3 klx over a 4.3 klx sky) to 85°.
struct Scene {
  Layout layout;
  Image img;
  SkyTruth truth;
  Vec3 sun;
  double edn = 0.0;  // the disk's E_dn (lx), 0 without one
};

struct SceneSpec {
  LayoutKind kind = LayoutKind::kLatLong;
  int latlong_width = 1024;  // other layouts: default_size's equivalent
  SkySpec sky = SkySpec::cie_standard(12);
  double azimuth_deg = 33.0;  // off the axis planes: see SixNormals
  double elevation_deg = 40.0;
  bool sun_disk = true;
  CaptureDefects defects;
};

Scene make_scene(const SceneSpec& p) {
  int w = 0, h = 0;
  default_size(p.kind, p.latlong_width, &w, &h);
  Scene s{Layout(p.kind, w, h), Image(), SkyTruth(), direction_from_deg(p.azimuth_deg, p.elevation_deg)};
  const IesDaylight day = ies_daylight(IesSky::kClear, p.elevation_deg * kDeg);
  SkyRenderSpec r;
  r.sky = p.sky;
  r.sun_direction = s.sun;
  r.zenith_luminance_nits = SkyModel(p.sky, s.sun).zenith_for_horizontal(day.sky_horizontal_lux);
  r.sun_direct_normal_lux = p.sun_disk ? day.direct_normal_lux * p.defects.sun_scale : 0.0;
  r.sun_angular_radius_rad = kSunRadiusRad;
  r.nits_per_unit = kK;
  s.edn = r.sun_direct_normal_lux;
  s.truth = render_sky(s.layout, r, &s.img);
  if (p.defects.any()) apply_defects(s.layout, p.defects, s.truth.ground_luminance_nits / kK, &s.img);
  return s;
}

DefectReport defects_of(const Image& img, const Layout& layout) {
  RangeAnalysis a(layout, kW);
  a.add_rows(0, img.height(), img.plane(0), img.plane(1), img.plane(2));
  return a.finish(kK).defects;
}

// Extracts in place: s.img becomes the cut map.
ExtractResult extract(Scene* s, ExtractOptions o = {}) {
  o.nits_per_unit = kK;
  return extract_sources(&s->img, s->layout, kW, defects_of(s->img, s->layout), o, true);
}

// Illuminance (lx) on the six axis normals: ±Y the contract's up/down integrals, ±X and ±Z the
// photometry pass's extra normal (pixel-centre directions, exact solid angles).
std::array<double, 6> six_normals(const Image& img, const Layout& layout) {
  std::array<double, 6> e{};
  for (int a : {0, 1, 4, 5}) {
    const PhotometryPass p = measure(img, layout, kW, kAxes[a]);
    e[a] = p.normal_illuminance() * kK;
    if (a == 0) {
      e[2] = p.horizontal_up() * kK;
      e[3] = p.horizontal_down() * kK;
    }
  }
  return e;
}

// What directional lights give each axis normal: E⊥ · max(0, n·d).
std::array<double, 6> lights_on_normals(const std::vector<CutSource>& sources) {
  std::array<double, 6> e{};
  for (const auto& c : sources)
    for (int a = 0; a < 6; ++a) e[a] += c.light.illuminance_lux * std::max(0.0, kAxes[a].dot(c.light.direction));
  return e;
}

// The angle (radians) within which a source's pixels lie around its light's direction: the
// farthest pixel centre plus that pixel's own size.
double source_extent_rad(const CutSource& c, const Layout& layout) {
  double extent = 0;
  for (const auto p : c.pixels) {
    const int i = static_cast<int>(p % layout.width()), j = static_cast<int>(p / layout.width());
    Vec3 d;
    layout.pixel_direction(i, j, &d);
    extent = std::max(extent, angle_deg(d, c.light.direction) * kDeg + std::sqrt(layout.solid_angle(i, j)));
  }
  return extent;
}

// The balance original = cut map + lights on the six normals. Why some normals are set apart: a
// directional light gives E·max(0, n·d) at its centroid, so it matches its pixels only on normals
// that see the whole source (docs/formulas.md §10: "to within the source's angular size"); a source
// that straddles a normal's horizon (|n·d| < sin extent) can only be bounded there, by what the
// source carries across that horizon, E·sin(extent). ±Y are never straddled: sources stay
// above the horizon.
struct Balance {
  double worst = 0;        // relative error on the normals that see each source whole
  std::string axis = "-";  // where it is
  int straddled = 0;       // normals checked against the bound instead
  bool straddle_ok = true;
};

Balance energy_balance(const std::array<double, 6>& original, const std::array<double, 6>& cut,
                       const std::vector<CutSource>& sources, const Layout& layout) {
  Balance b;
  const auto lights = lights_on_normals(sources);
  for (int a = 0; a < 6; ++a) {
    double bound = 0;
    for (const auto& c : sources) {
      const double extent = source_extent_rad(c, layout);
      if (std::fabs(kAxes[a].dot(c.light.direction)) < std::sin(extent))
        bound += c.light.illuminance_lux * std::sin(extent);
    }
    const double err = std::fabs(cut[a] + lights[a] - original[a]);
    if (bound > 0) {
      ++b.straddled;
      b.straddle_ok = b.straddle_ok && err <= bound + kEnergyTol * original[a];
      continue;
    }
    if (err / original[a] > b.worst) {
      b.worst = err / original[a];
      b.axis = kAxisNames[a];
    }
  }
  return b;
}

// Adds a disk of normal illuminance rgb·w·K (rgb: pixel units × sr, as Light::rgb_irradiance)
// and angular radius r around dir, with the renderer's exact coverage.
void add_disk(const Layout& layout, const Vec3& dir, double radius_rad, const std::array<double, 3>& rgb_sr,
              Image* img) {
  const double omega = 2.0 * kPi * (1.0 - std::cos(radius_rad));
  for (const DiskCoverage& p : disk_coverage(layout, dir, radius_rad))
    for (int c = 0; c < 3; ++c) img->at(c, p.x, p.y) += static_cast<float>(rgb_sr[c] / omega * p.coverage);
}

// A lamp of normal illuminance e_lux (neutral-warm, like the sun's colour) as pixel RGB × sr.
std::array<double, 3> warm_rgb_sr(double e_lux) {
  const std::array<double, 3> c{1.04, 1.0, 0.9};
  const double y = kW[0] * c[0] + kW[1] * c[1] + kW[2] * c[2];
  return {c[0] / y * e_lux / kK, c[1] / y * e_lux / kK, c[2] / y * e_lux / kK};
}

const CutSource* only_sun(const ExtractResult& r) {
  const CutSource* sun = nullptr;
  int suns = 0;
  for (const auto& c : r.sources)
    if (c.light.kind == "sun") {
      sun = &c;
      ++suns;
    }
  return suns == 1 ? sun : nullptr;
}

// Why a quarter of 180°/H for lat-long: that is the map's pixel pitch (a row's height; columns
// are as wide at the equator), the required "quarter pixel"; 0.05° wins from 2k up.
double direction_tol_deg(const Layout& layout) {
  return std::max(0.05, 0.25 * 180.0 / layout.height());
}

// The angular size of the pixel holding direction d: √Ω, for layouts whose pixels vary.
double local_pixel_deg(const Layout& layout, const Vec3& d) {
  double x = 0, y = 0;
  layout.image_point(d, &x, &y);
  const int i = std::clamp(static_cast<int>(x), 0, layout.width() - 1);
  const int j = std::clamp(static_cast<int>(y), 0, layout.height() - 1);
  return std::sqrt(layout.solid_angle(i, j)) / kDeg;
}

// Relative standard deviation of the sun's measured energy under CaptureDefects noise σ
// (independent per channel and pixel): σ_Y/Y of a pixel is σ·√Σ(w_c v_c)²/Σ w_c v_c, and the
// pixels add with weights L_i Ω_i, so the sum's is that × √Σ(c_i Ω_i)² / Σ c_i Ω_i — the required
// σ/√N with N the disk's effective pixel count.
double sun_noise_rel(const Layout& layout, const Vec3& sun, double sigma) {
  const std::array<double, 3> c{1.04, 1.0, 0.9};
  double y = 0, y2 = 0;
  for (int k = 0; k < 3; ++k) {
    y += kW[k] * c[k];
    y2 += kW[k] * kW[k] * c[k] * c[k];
  }
  double s1 = 0, s2 = 0;
  for (const DiskCoverage& p : disk_coverage(layout, sun, kSunRadiusRad)) {
    const double e = p.coverage * layout.solid_angle(p.x, p.y);
    s1 += e;
    s2 += e * e;
  }
  return sigma * std::sqrt(y2) / y * std::sqrt(s2) / s1;
}

// The worst numbers of each criterion over every case, printed at the end for the record.
struct Worst {
  double direction_deg = 0, direction_px = 0, illuminance = 0, energy = 0;
  int straddled = 0;
  void print(const char* what) const {
    std::printf("[ measured ] %s: direction %.4f° (%.3f px), illuminance %.4f %%, energy %.5f %% "
                "(%d straddled normals within their bound)\n",
                what, direction_deg, direction_px, 100.0 * illuminance, 100.0 * energy, straddled);
  }
};

// Which balance a round trip checks: each normal is a full pass over the map.
enum class Energy { kSixNormals, kHorizontal, kNone };

// One unclipped-sun round trip on a scene: exactly one light, of kind sun, at the truth's
// direction, carrying E_dn, with energy conserved. label names the case.
void check_sun_round_trip(Scene s, const std::string& label, Worst* worst, Energy check = Energy::kSixNormals) {
  const bool six = check == Energy::kSixNormals;
  std::array<double, 6> original{};
  double up_before = 0;
  if (six) original = six_normals(s.img, s.layout);
  else if (check == Energy::kHorizontal) up_before = measure(s.img, s.layout, kW).horizontal_up() * kK;
  const ExtractResult r = extract(&s);
  const CutSource* sun = only_sun(r);
  ASSERT_NE(sun, nullptr) << label << ": expected exactly one sun among " << r.sources.size() << " lights";
  EXPECT_EQ(r.sources.size(), 1u) << label;
  const double dir = angle_deg(sun->light.direction, s.sun);
  EXPECT_LE(dir, direction_tol_deg(s.layout)) << label;
  const double e = sun->light.illuminance_lux / s.edn - 1.0;
  EXPECT_LE(std::fabs(e), kIlluminanceTol) << label << ": " << sun->light.illuminance_lux << " lx vs E_dn " << s.edn
                                           << " (" << sun->light.pixels << " px, radius "
                                           << sun->light.angular_radius_deg << "°)";
  EXPECT_FALSE(sun->light.saturated) << label;
  double energy = 0;
  if (six) {
    const Balance b = energy_balance(original, six_normals(s.img, s.layout), r.sources, s.layout);
    EXPECT_LE(b.worst, kEnergyTol) << label << " (worst normal " << b.axis << ")";
    EXPECT_TRUE(b.straddle_ok) << label;
    energy = b.worst;
    worst->straddled += b.straddled;
  } else if (check == Energy::kHorizontal) {
    const double up_after = measure(s.img, s.layout, kW).horizontal_up() * kK;
    double lights = 0;
    for (const auto& c : r.sources) lights += c.light.horizontal_illuminance_lux();
    energy = std::fabs(up_after + lights - up_before) / up_before;
    EXPECT_LE(energy, kEnergyTol) << label << " (horizontal)";
  }
  worst->direction_deg = std::max(worst->direction_deg, dir);
  worst->direction_px = std::max(worst->direction_px, dir / (180.0 / s.layout.height()));
  worst->illuminance = std::max(worst->illuminance, std::fabs(e));
  worst->energy = std::max(worst->energy, energy);
}

std::string label_of(const SceneSpec& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %s width %d az %g el %g noise %g", layout_name(p.kind).data(),
                p.sky.name().c_str(), p.latlong_width, p.azimuth_deg, p.elevation_deg, p.defects.noise_sigma);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// Direction, illuminance and energy over the required ranges.

TEST(Extract, SunOverElevationsAndClearSkyTypes) {
  // The required elevations, each with two of the CIE clear types 7–15, every type at least once
  // (the whole 9 × 6 product costs 20 s), at 1k (0.35° pixels), the sun's azimuth stepped
  // through every sector and off the axis planes. Low suns meet the steepest circumsolar skies
  // (13 at 3°, 14 at 10°); 14 and 15 at 3° are in LowSunUnderSteepCircumsolarSky.
  struct Case { double el; int types[2]; };
  Worst worst;
  int n = 0;
  for (const Case& c : {Case{3, {7, 13}}, Case{10, {8, 14}}, Case{25, {9, 15}}, Case{45, {10, 12}},
                        Case{70, {11, 13}}, Case{85, {12, 14}}})
    for (int type : c.types) {
      SceneSpec p;
      p.sky = SkySpec::cie_standard(type);
      p.elevation_deg = c.el;
      p.azimuth_deg = -157.0 + 47.0 * (n++ % 7);
      check_sun_round_trip(make_scene(p), label_of(p), &worst);
    }
  worst.print("1k, CIE 7-15, 3-85 deg");
}

// Under the steep circumsolar sky of CIE types 14 and 15 a 3° sun's region first grows to its
// radius R (≈ 2°: the sky there is above T_min = 4 B); the region is then shrunk to what stands
// 1.5× above the fill from its ring, which leaves that sky in the map. Before the shrink the
// light took 0.54–0.64 % of E_dn more than the disk held (+12 to +15 lx of 2306 lx).
TEST(Extract, LowSunUnderSteepCircumsolarSky) {
  Worst worst;
  for (int type : {14, 15})
    for (int width : {1024, 2048}) {
      SceneSpec p;
      p.sky = SkySpec::cie_standard(type);
      p.elevation_deg = 3.0;
      p.azimuth_deg = 125.0;
      p.latlong_width = width;
      check_sun_round_trip(make_scene(p), label_of(p), &worst);
    }
  worst.print("low sun, CIE 14-15");
}

TEST(Extract, SunAtEveryWidth) {
  // 1k is the test above. 2k with the six normals; 4k with 1 % sensor noise (why 0.5 % is still
  // honest: SunWithSensorNoise; at 62° the disk covers ~60 pixels of 4k) and the horizontal
  // balance; 8k (8192 × 4096, 400 MB of float) for direction and illuminance only — each
  // balance there is two more full passes (2 s), and the balance is exact by construction at
  // every width.
  Worst worst;
  struct Case { int width; int type; double az, el, sigma; };
  for (const Case& c : {Case{2048, 9, 33, 55, 0}, Case{4096, 14, 101, 62, 0.01}, Case{8192, 12, -71, 20, 0}}) {
    SceneSpec p;
    p.latlong_width = c.width;
    p.sky = SkySpec::cie_standard(c.type);
    p.azimuth_deg = c.az;
    p.elevation_deg = c.el;
    p.defects.noise_sigma = c.sigma;
    if (c.sigma > 0) {
      const Layout layout(LayoutKind::kLatLong, c.width, c.width / 2);
      ASSERT_LE(4.0 * sun_noise_rel(layout, direction_from_deg(c.az, c.el), c.sigma), kIlluminanceTol);
    }
    const Energy energy = c.width <= 2048 ? Energy::kSixNormals : c.width <= 4096 ? Energy::kHorizontal : Energy::kNone;
    check_sun_round_trip(make_scene(p), label_of(p), &worst, energy);
  }
  worst.print("widths 2k-8k");
}

TEST(Extract, SunWithSensorNoise) {
  // Multiplicative noise σ per channel and pixel. Why these σ: the sun's energy is a sum over
  // its pixels, so its relative error is ≈ 0.75 σ/√N_eff (sun_noise_rel, from the disk's own
  // coverage: N_eff ≈ 3 at 1k, 10 at 2k); σ is chosen per width so that the required 0.5 % is at
  // least 4 of those standard deviations (asserted), an honest bound rather than a lucky seed.
  // 1 % noise is at 4k (SunAtEveryWidth), 3 % on the skies without a sun (NoSun...).
  Worst worst;
  struct Case { int width; double sigma; int type; double az, el; };
  int n = 0;
  for (const Case& c : {Case{1024, 0.002, 7, 17, 3}, Case{1024, 0.002, 15, -44, 85},
                        Case{1024, 0.002, 11, 139, 25}, Case{2048, 0.004, 12, 78, 45}}) {
    SceneSpec p;
    p.latlong_width = c.width;
    p.sky = SkySpec::cie_standard(c.type);
    p.elevation_deg = c.el;
    p.azimuth_deg = c.az;
    p.defects.noise_sigma = c.sigma;
    p.defects.seed = static_cast<std::uint32_t>(7 + n++);
    const Layout layout(LayoutKind::kLatLong, c.width, c.width / 2);
    const double rel = sun_noise_rel(layout, direction_from_deg(c.az, c.el), c.sigma);
    ASSERT_LE(4.0 * rel, kIlluminanceTol) << "σ " << c.sigma << " at " << c.width << " is too large for 0.5 %";
    check_sun_round_trip(make_scene(p), label_of(p), &worst);
  }
  worst.print("noise");
}

// ---------------------------------------------------------------------------------------------
// No sun where there is none.

TEST(Extract, NoSunOnOvercastAndUniformSkies) {
  std::vector<SkySpec> skies;
  for (int type = 1; type <= 5; ++type) skies.push_back(SkySpec::cie_standard(type));
  skies.push_back(SkySpec::simple(SkyKind::kCieOvercast));
  skies.push_back(SkySpec::cie_custom({0.0, -1.0, 0.0, -1.0, 0.0}));  // L = L_z everywhere
  int n = 0;
  for (const SkySpec& sky : skies) {
    // Half the skies with 3 % sensor noise (a poor camera), alternately.
    const double sigma = (n++ % 2) ? 0.03 : 0.0;
    SceneSpec p;
    p.sky = sky;
    p.sun_disk = false;
    p.elevation_deg = 40.0;
    p.defects.noise_sigma = sigma;
    p.latlong_width = 512;  // nothing small to resolve
    Scene s = make_scene(p);
    const Image before = s.img;
    const ExtractResult r = extract(&s);
    for (const auto& c : r.sources)
      EXPECT_NE(c.light.kind, "sun") << sky.name() << " noise " << sigma << ": " << c.light.extra.dump();
    // Nothing on these skies stands 20× above its segment: no source at all, a normal result
    // (not an error), and the map is left as it was.
    EXPECT_EQ(r.sources.size(), 0u) << sky.name() << " noise " << sigma;
    EXPECT_EQ(r.regions_found, 0) << sky.name() << " noise " << sigma;
    EXPECT_EQ(r.sun_sky_ratio, 0.0);
    EXPECT_EQ(r.lights_horizontal_lux, 0.0);
    bool same = true;
    for (int c = 0; c < 3; ++c)
      same = same && std::equal(before.plane(c), before.plane(c) + before.pixel_count(), s.img.plane(c));
    EXPECT_TRUE(same) << sky.name();
  }
}

TEST(Extract, BlackMapHasNoSource) {
  // A map of zeros: no source, no error (the 1 cd/m² floor keeps thresholds positive).
  const Layout layout(LayoutKind::kLatLong, 256, 128);
  Image img(256, 128);
  const ExtractResult r = extract_sources(&img, layout, kW, defects_of(img, layout), ExtractOptions{});
  EXPECT_TRUE(r.sources.empty());
  EXPECT_EQ(r.sky_horizontal_lux_before, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Re-insertion: the lights put back as disks of their own size reproduce the original.

TEST(Extract, ReinsertedLightsReproduceTheOriginal) {
  double worst = 0;
  std::string worst_case;
  struct Case { int type; double el, az; int width; };
  for (const Case& c : {Case{7, 10, 33, 1024}, Case{12, 45, -120, 1024}, Case{15, 80, 150, 1024},
                        Case{9, 3, -20, 1024}, Case{13, 25, 100, 1024}}) {
    SceneSpec p;
    p.sky = SkySpec::cie_standard(c.type);
    p.elevation_deg = c.el;
    p.azimuth_deg = c.az;
    p.latlong_width = c.width;
    Scene s = make_scene(p);
    const auto original = six_normals(s.img, s.layout);
    const ExtractResult r = extract(&s);
    ASSERT_FALSE(r.sources.empty());
    for (const auto& src : r.sources) {
      const Light& l = src.light;
      // rgb_irradiance is what a renderer gets: its luminance is the light's illuminance.
      const double y = kW[0] * l.rgb_irradiance[0] + kW[1] * l.rgb_irradiance[1] + kW[2] * l.rgb_irradiance[2];
      EXPECT_NEAR(y * kK / l.illuminance_lux, 1.0, 1e-9);
      // Why the light's own radius (from its solid angle), at least the sun's: that is the size
      // the document gives a renderer.
      add_disk(s.layout, l.direction, std::max(l.angular_radius_deg * kDeg, kSunRadiusRad), l.rgb_irradiance, &s.img);
    }
    const auto back = six_normals(s.img, s.layout);
    for (int a = 0; a < 6; ++a) {
      const double err = std::fabs(back[a] / original[a] - 1.0);
      EXPECT_LE(err, kReinsertTol) << "cie:" << c.type << " el " << c.el << " normal " << kAxisNames[a];
      if (err > worst) {
        worst = err;
        worst_case = "cie:" + std::to_string(c.type) + " el " + std::to_string(c.el) + " " + kAxisNames[a];
      }
    }
  }
  std::printf("[ measured ] re-insertion: worst %.5f %% (%s)\n", 100.0 * worst, worst_case.c_str());
}

// ---------------------------------------------------------------------------------------------
// Layouts, seams and poles.

TEST(Extract, EveryLayoutFindsTheSameSunOnce) {
  // Rendered directly into each layout at the equivalent of a 1k lat-long (cube faces 256, balls
  // 512). Why one local pixel: the layouts' pixels differ in size and shape (a ball's rim is
  // stretched, a cube's corners are small); the sun must be found where its pixels are.
  struct Case { LayoutKind kind; double az, el; };
  const double corner_el = std::atan(1.0 / std::sqrt(2.0)) / kDeg;  // (±1, 1, ±1): three cube faces meet
  double worst_px = 0, worst_e = 0, worst_energy = 0;
  int straddled = 0;
  for (const Case& c : {Case{LayoutKind::kLatLong, 33, 40}, Case{LayoutKind::kCubeVCross, 33, 40},
                        Case{LayoutKind::kCubeVCross, 45, corner_el}, Case{LayoutKind::kCubeStrip, 33, 40},
                        Case{LayoutKind::kCubeStrip, -45, corner_el}, Case{LayoutKind::kCubeHCross, 135, 10},
                        Case{LayoutKind::kMirrorBall, 33, 40}, Case{LayoutKind::kMirrorBall, 120, 20},
                        Case{LayoutKind::kAngular, 150, 30}}) {
    SceneSpec p;
    p.kind = c.kind;
    p.azimuth_deg = c.az;
    p.elevation_deg = c.el;
    const std::string label = label_of(p);
    Scene s = make_scene(p);
    const auto original = six_normals(s.img, s.layout);
    const ExtractResult r = extract(&s);
    EXPECT_EQ(r.sources.size(), 1u) << label;
    const CutSource* sun = only_sun(r);
    ASSERT_NE(sun, nullptr) << label;
    const double px = local_pixel_deg(s.layout, s.sun);
    const double dir = angle_deg(sun->light.direction, s.sun);
    EXPECT_LE(dir, std::max(px, 0.05)) << label << " (pixel " << px << "°)";
    const double e = std::fabs(sun->light.illuminance_lux / s.edn - 1.0);
    EXPECT_LE(e, kIlluminanceTol) << label;
    const Balance b = energy_balance(original, six_normals(s.img, s.layout), r.sources, s.layout);
    EXPECT_LE(b.worst, kEnergyTol) << label << " " << b.axis;
    EXPECT_TRUE(b.straddle_ok) << label;
    worst_px = std::max(worst_px, dir / px);
    worst_e = std::max(worst_e, e);
    worst_energy = std::max(worst_energy, b.worst);
    straddled += b.straddled;
  }
  std::printf("[ measured ] layouts: direction %.3f px, illuminance %.4f %%, energy %.5f %% (%d straddled)\n",
              worst_px, 100.0 * worst_e, 100.0 * worst_energy, straddled);
}

// A sky without its disk, then a disk of E_dn whose coverage is sub-sampled over every pixel of
// the rows it can touch: exact near the pole, where lat-long pixels are far narrower than tall.
Scene pole_scene(double az_deg, double el_deg, int width) {
  SceneSpec p;
  p.azimuth_deg = az_deg;
  p.elevation_deg = el_deg;
  p.latlong_width = width;
  p.sun_disk = false;
  Scene s = make_scene(p);
  s.edn = ies_daylight(IesSky::kClear, el_deg * kDeg).direct_normal_lux;
  const Layout& l = s.layout;
  const double cos_r = std::cos(kSunRadiusRad), row_deg = 180.0 / l.height();
  const int j1 = static_cast<int>(std::ceil((90.0 - el_deg + kSunRadiusRad / kDeg) / row_deg)) + 1;
  constexpr int kSub = 16;
  std::vector<DiskCoverage> cov;
  double covered = 0;
  for (int j = 0; j < std::min(j1, l.height()); ++j)
    for (int i = 0; i < l.width(); ++i) {
      int inside = 0;
      for (int b = 0; b < kSub; ++b)
        for (int a = 0; a < kSub; ++a) {
          Vec3 d;
          l.direction(i + (a + 0.5) / kSub, j + (b + 0.5) / kSub, &d);
          inside += d.dot(s.sun) >= cos_r;
        }
      if (!inside) continue;
      cov.push_back({i, j, static_cast<double>(inside) / (kSub * kSub)});
      covered += cov.back().coverage * l.solid_angle(i, j);
    }
  const auto rgb = warm_rgb_sr(s.edn);
  for (const auto& c : cov)
    for (int ch = 0; ch < 3; ++ch) s.img.at(ch, c.x, c.y) += static_cast<float>(rgb[ch] / covered * c.coverage);
  return s;
}

TEST(Extract, SunOnTheSeamAndAtThePoleIsFoundOnce) {
  Worst worst;
  // az 180: the disk straddles the lat-long seam (columns 0 and W−1), and the ±X normals' horizon.
  struct Case { double az, el; int width; };
  for (const Case& c : {Case{180.0, 30.0, 1024}, Case{180.0, 5.0, 1024}, Case{-179.9, 60.0, 1024}}) {
    SceneSpec p;
    p.azimuth_deg = c.az;
    p.elevation_deg = c.el;
    p.latlong_width = c.width;
    check_sun_round_trip(make_scene(p), label_of(p), &worst);
  }
  // 89°: the disk spans 90 columns of two rows; 89.9°: it covers the pole.
  for (const Case& c : {Case{40.0, 89.0, 1024}, Case{-100.0, 89.9, 1024}})
    check_sun_round_trip(pole_scene(c.az, c.el, c.width),
                         "pole az " + std::to_string(c.az) + " el " + std::to_string(c.el) + " width " +
                             std::to_string(c.width),
                         &worst);
  worst.print("seam and pole");
}

// Regression (sky_render.cpp, fixed in 67bf418): disk_coverage striped a disk near the pole
// (34 of its 88 columns at 89° on 1k), which the extractor rightly took for 17 specks, no sun.
TEST(Extract, SunAtThePoleThroughRenderSky) {
  Worst worst;
  SceneSpec p;
  p.azimuth_deg = 40.0;
  p.elevation_deg = 89.0;
  check_sun_round_trip(make_scene(p), label_of(p), &worst);
}

// ---------------------------------------------------------------------------------------------
// Defects and options.

TEST(Extract, ClippedSunIsSaturatedAndEnergyStillBalances) {
  SceneSpec p;
  p.elevation_deg = 35.0;
  // Why 1e5 units (1.8·10⁷ cd/m²): the disk (~1.2·10⁹ cd/m²) clips 70× over, the sky (~10⁴
  // cd/m²) not at all; the clipped sun still gives ~4 klx, enough to be told from the sky.
  p.defects.clip_max = 1e5;
  Scene s = make_scene(p);
  ASSERT_TRUE(defects_of(s.img, s.layout).clipped());
  const auto original = six_normals(s.img, s.layout);
  const ExtractResult r = extract(&s);
  const CutSource* sun = only_sun(r);
  ASSERT_NE(sun, nullptr);
  EXPECT_TRUE(sun->light.saturated);
  // Clipping only removes energy: the light carries less than E_dn, and sits where the sun is.
  EXPECT_LT(sun->light.illuminance_lux, s.edn);
  EXPECT_LE(angle_deg(sun->light.direction, s.sun), direction_tol_deg(s.layout));
  const Balance b = energy_balance(original, six_normals(s.img, s.layout), r.sources, s.layout);
  EXPECT_LE(b.worst, kEnergyTol) << b.axis;
  EXPECT_EQ(b.straddled, 0);
  std::printf("[ measured ] clipped: %.0f lx of E_dn %.0f, energy %.5f %%\n", sun->light.illuminance_lux, s.edn,
              100.0 * b.worst);
}

// A 1k sky with the sun and two warm lamps of 0.4° radius, 6 and 2 klx, far from it and each
// other.
struct ThreeSources {
  Scene s;
  Vec3 lamp1 = direction_from_deg(-100.0, 20.0), lamp2 = direction_from_deg(150.0, 60.0);
  static constexpr double kLamp1 = 6000.0, kLamp2 = 2000.0;
  ThreeSources() : s(make_scene(SceneSpec{})) {
    add_disk(s.layout, lamp1, 0.4 * kDeg, warm_rgb_sr(kLamp1), &s.img);
    add_disk(s.layout, lamp2, 0.4 * kDeg, warm_rgb_sr(kLamp2), &s.img);
  }
};

void expect_balance(const std::array<double, 6>& original, const Scene& s, const ExtractResult& r,
                    const std::string& label) {
  const Balance b = energy_balance(original, six_normals(s.img, s.layout), r.sources, s.layout);
  EXPECT_LE(b.worst, kEnergyTol) << label << " " << b.axis;
  EXPECT_TRUE(b.straddle_ok) << label;
}

TEST(Extract, FindsEveryLampAndKeepsOneSun) {
  ThreeSources t;
  const auto original = six_normals(t.s.img, t.s.layout);
  const ExtractResult r = extract(&t.s);
  ASSERT_EQ(r.sources.size(), 3u);
  ASSERT_NE(only_sun(r), nullptr);
  // Strongest first; the lamps are bright sources with their own energy (the sky under a 0.4°
  // disk is below 0.1 % of them here).
  EXPECT_EQ(r.sources[0].light.kind, "sun");
  EXPECT_LE(angle_deg(r.sources[0].light.direction, t.s.sun), direction_tol_deg(t.s.layout));
  EXPECT_EQ(r.sources[1].light.kind, "bright-source");
  EXPECT_NEAR(r.sources[1].light.illuminance_lux / ThreeSources::kLamp1, 1.0, kIlluminanceTol);
  EXPECT_NEAR(r.sources[2].light.illuminance_lux / ThreeSources::kLamp2, 1.0, kIlluminanceTol);
  EXPECT_LE(angle_deg(r.sources[1].light.direction, t.lamp1), direction_tol_deg(t.s.layout));
  EXPECT_LE(angle_deg(r.sources[2].light.direction, t.lamp2), direction_tol_deg(t.s.layout));
  expect_balance(original, t.s, r, "three sources");
}

TEST(Extract, MaxLightsAndMinIlluminanceLeaveTheRestInTheMap) {
  struct Case { int max_lights; double min_lux; std::size_t expect; };
  for (const Case& c : {Case{1, 0.0, 1}, Case{0, 0.0, 0}, Case{16, 3000.0, 2}}) {
    ThreeSources t;
    const auto original = six_normals(t.s.img, t.s.layout);
    ExtractOptions o;
    o.max_lights = c.max_lights;
    o.min_illuminance_lux = c.min_lux;
    const ExtractResult r = extract(&t.s, o);
    const std::string label = "max " + std::to_string(c.max_lights) + " min " + std::to_string(c.min_lux);
    EXPECT_EQ(r.regions_found, 3) << label;
    ASSERT_EQ(r.sources.size(), c.expect) << label;
    for (const auto& src : r.sources) EXPECT_GE(src.light.illuminance_lux, c.min_lux) << label;
    if (!r.sources.empty()) {
      EXPECT_EQ(r.sources[0].light.kind, "sun") << label;
    }
    // What was not kept is still in the map: the balance holds with the kept lights alone.
    expect_balance(original, t.s, r, label);
  }
}

TEST(Extract, AbsoluteThresholdsOverrideTheFactors) {
  {
    // A peak threshold above the brightest pixel: nothing is a source.
    ThreeSources t;
    ExtractOptions o;
    o.peak_nits = 1e12;
    const ExtractResult r = extract(&t.s, o);
    EXPECT_TRUE(r.sources.empty());
    for (const auto& g : r.segments)
      if (g.searched && g.solid_angle_sr > 0) {
        EXPECT_EQ(g.peak_threshold_nits, 1e12);
      }
  }
  {
    // Between the lamps' peaks and the sun's: only the sun. The disk is 1.2·10⁹ cd/m² where it
    // covers a whole pixel; a 6 klx lamp of 0.4° is 3.9·10⁷ cd/m².
    ThreeSources t;
    ExtractOptions o;
    o.peak_nits = 2e8;
    const ExtractResult r = extract(&t.s, o);
    ASSERT_EQ(r.sources.size(), 1u);
    EXPECT_LE(angle_deg(r.sources[0].light.direction, t.s.sun), direction_tol_deg(t.s.layout));
  }
  {
    // A high source minimum (with a peak threshold above it: rim pixels between the two would
    // start sources of their own) takes fewer pixels than the default — only those the disk
    // covers well — and energy still balances: what is not taken stays in the map.
    Scene a = make_scene(SceneSpec{}), b = make_scene(SceneSpec{});
    const auto original = six_normals(b.img, b.layout);
    const ExtractResult ra = extract(&a);
    ExtractOptions o;
    o.peak_nits = 6e8;
    o.min_nits = 3e8;
    const ExtractResult rb = extract(&b, o);
    ASSERT_EQ(ra.sources.size(), 1u);
    ASSERT_EQ(rb.sources.size(), 1u);
    EXPECT_LT(rb.sources[0].light.pixels, ra.sources[0].light.pixels);
    EXPECT_LT(rb.sources[0].light.illuminance_lux, ra.sources[0].light.illuminance_lux);
    for (const auto& g : rb.segments)
      if (g.searched && g.solid_angle_sr > 0) {
        EXPECT_EQ(g.min_nits, 3e8);
      }
    expect_balance(original, b, rb, "min_nits");
  }
}

TEST(Extract, RadiusOverrideSplitsALargeSource) {
  // A lamp of 1° radius at 1k: the default radius holds it in one source; a fixed 0.75° radius
  // (above the two-pixel floor, 0.70° at 1k) cannot, so it becomes several sources, which
  // together still carry everything.
  const Vec3 lamp = direction_from_deg(-60.0, 30.0);
  for (bool fixed : {false, true}) {
    SceneSpec p;
    p.sun_disk = false;
    Scene s = make_scene(p);
    add_disk(s.layout, lamp, 1.0 * kDeg, warm_rgb_sr(20000.0), &s.img);
    const auto original = six_normals(s.img, s.layout);
    ExtractOptions o;
    o.sources = SourcePolicy::kAll;  // the pieces border each other: the compact rule keeps none
    if (fixed) o.radius_deg = 0.75;
    const ExtractResult r = extract(&s, o);
    if (!fixed) {
      ASSERT_EQ(r.sources.size(), 1u);
      EXPECT_NEAR(r.sources[0].light.illuminance_lux / 20000.0, 1.0, kIlluminanceTol);
      EXPECT_LE(angle_deg(r.sources[0].light.direction, lamp), direction_tol_deg(s.layout));
    } else {
      EXPECT_GT(r.sources.size(), 1u);
      double sum = 0;
      for (const auto& src : r.sources) sum += src.light.illuminance_lux;
      // Why 1 %: the pieces' illuminances add as vectors, not as magnitudes, over a 1° disk.
      EXPECT_NEAR(sum / 20000.0, 1.0, 0.01);
      for (const auto& g : r.segments)
        if (g.searched && g.solid_angle_sr > 0) {
          EXPECT_EQ(g.radius_deg, 0.75);
        }
    }
    expect_balance(original, s, r, fixed ? "fixed radius" : "default radius");
  }
}

TEST(Extract, LowerHemisphereOnlyOnRequest) {
  // A lamp 20° below the horizon (a reflection): left in the map by default, found on request.
  const Vec3 lamp = direction_from_deg(70.0, -20.0);
  for (bool lower : {false, true}) {
    Scene s = make_scene(SceneSpec{});
    add_disk(s.layout, lamp, 0.4 * kDeg, warm_rgb_sr(3000.0), &s.img);
    ExtractOptions o;
    o.lower_hemisphere = lower;
    const ExtractResult r = extract(&s, o);
    int found = 0;
    for (const auto& src : r.sources)
      if (angle_deg(src.light.direction, lamp) < 0.5) {
        ++found;
        EXPECT_EQ(src.light.kind, "bright-source");
        EXPECT_NEAR(src.light.illuminance_lux / 3000.0, 1.0, kIlluminanceTol);
      }
    EXPECT_EQ(found, lower ? 1 : 0);
    EXPECT_NE(only_sun(r), nullptr);
  }
}

// A flat-topped sun: six equal neutral pixels at the file's maximum over a clear sky, in a float
// map. Carrying 59.9 klx (0.65 × the clear-sky 92 klx at 40°) it is a sun the camera kept (a
// uniform disc, a calibrated map), not a clip; the same plateau at a twentieth of that is clipped.
// Regression: every flat top was called saturated, and compensation raised a captured 59.9 klx.
TEST(Extract, FlatTopIsSaturatedOnlyBelowAPlausibleSun) {
  for (double e_lux : {59900.0, 2995.0}) {
    SceneSpec p;
    p.sun_disk = false;
    Scene s = make_scene(p);
    const int w = s.layout.width(), h = s.layout.height();
    const int i0 = static_cast<int>((p.azimuth_deg / 360.0 + 0.5) * w);
    const int j0 = static_cast<int>((90.0 - p.elevation_deg) / 180.0 * h);
    double omega = 0.0;
    for (int j = j0; j < j0 + 2; ++j)
      for (int i = i0; i < i0 + 3; ++i) omega += s.layout.solid_angle(i, j);
    const float v = static_cast<float>(e_lux / (kK * omega));
    for (int j = j0; j < j0 + 2; ++j)
      for (int i = i0; i < i0 + 3; ++i)
        for (int ch = 0; ch < 3; ++ch) s.img.plane(ch)[static_cast<std::size_t>(j) * w + i] = v;
    const DefectReport d = defects_of(s.img, s.layout);
    ASSERT_TRUE(d.plateau) << e_lux;
    const ExtractResult r = extract(&s);
    const CutSource* sun = only_sun(r);
    ASSERT_NE(sun, nullptr) << e_lux;
    const bool captured = e_lux > 10000.0;
    EXPECT_EQ(sun->light.saturated, !captured) << e_lux;
    const std::string why = sun->light.extra.value("saturation", "");
    EXPECT_NE(why.find(captured ? "captured, not clipped" : "clipped in the capture"), std::string::npos) << why;
  }
}

// The paper's central case: a sun 5× under-exposed and clipped at twice the circumsolar sky (its
// plateau far below T_peak, 20× the segment's median) is still found, as a saturated sun where
// the sun is. Regression: such a plateau gave no light at all.
TEST(Extract, SunClippedNearTheSkyIsFoundSaturated) {
  for (double el : {12.0, 40.0, 70.0}) {
    SceneSpec p;
    p.elevation_deg = el;
    p.sun_disk = false;
    const Scene sky = make_scene(p);
    float circumsolar = 0.0f;  // the brightest sky pixel's largest channel
    for (int ch = 0; ch < 3; ++ch)
      for (std::size_t n = 0; n < sky.img.pixel_count(); ++n) circumsolar = std::max(circumsolar, sky.img.plane(ch)[n]);
    p.sun_disk = true;
    p.defects.sun_scale = 0.2;
    p.defects.clip_max = 2.0 * circumsolar;
    Scene s = make_scene(p);
    const ExtractResult r = extract(&s);
    const CutSource* sun = only_sun(r);
    ASSERT_NE(sun, nullptr) << el;
    EXPECT_TRUE(sun->light.saturated) << el;
    EXPECT_LE(angle_deg(sun->light.direction, s.sun), std::max(sun->light.angular_radius_deg, direction_tol_deg(s.layout)))
        << el;
  }
}

}  // namespace
}  // namespace probe
