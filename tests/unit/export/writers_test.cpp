// Each writer's scene, read back by that target's own documented rules (restated here, not
// taken from libprobe): the sun extracted from a map with one bright pixel, and the map's pixel
// itself, must point the way the pixel was seen.
#include "probe/export/writers.h"
#include "probe/core/math.h"

#include "probe/core/error.h"
#include "probe/core/image.h"
#include "probe/photometry/range.h"
#include "probe/sun/extract.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

namespace probe {
namespace {

constexpr int kW = 256, kH = 128;
// The bright pixel: column 157, row 40 (map azimuth 360((157.5)/256 − ½) = 41.48°, elevation
// 90 − 180 · 40.5/128 = 33.05°).
constexpr int kSunI = 157, kSunJ = 40;

// docs/conventions.md (Frames), restated.
Vec3 ours(double az_deg, double el_deg) {
  const double a = az_deg * kPi / 180, e = el_deg * kPi / 180;
  return Vec3(std::sin(a) * std::cos(e), std::sin(e), -std::cos(a) * std::cos(e));
}
double sun_u() { return (kSunI + 0.5) / kW; }  // lat-long image coordinates of the pixel centre
double sun_v() { return (kSunJ + 0.5) / kH; }  // from the top
Vec3 sun_direction() { return ours(360.0 * (sun_u() - 0.5), 90.0 - 180.0 * sun_v()); }

// q v q* for q = (w, x, y, z).
Vec3 rotate(double w, double x, double y, double z, const Vec3& v) {
  const Vec3 u(x, y, z);
  return v * (w * w - u.dot(u)) + u * (2 * u.dot(v)) + u.cross(v) * (2 * w);
}

std::vector<double> numbers(const std::string& s) {
  std::vector<double> out;
  static const std::regex kNumber(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), kNumber); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

// The first capture of re in text.
std::string find(const std::string& text, const std::string& re) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(re))) return "";
  return m[1].str();
}

struct Fixture {
  ExportScene scene;
  Light sun;
};

// A uniform sky with the one bright pixel, through the sun extraction of probe-sun-extract.
const Fixture& fixture() {
  static const Fixture f = [] {
    const Layout layout(LayoutKind::kLatLong, kW, kH);
    Image img(kW, kH);
    for (int j = 0; j < kH; ++j)
      for (int i = 0; i < kW; ++i)
        for (int c = 0; c < 3; ++c) img.at(c, i, j) = j < kH / 2 ? 1.0f : 0.3f;
    const float sun_rgb[3] = {50000.0f, 48000.0f, 45000.0f};
    for (int c = 0; c < 3; ++c) img.at(c, kSunI, kSunJ) = sun_rgb[c];
    ExtractOptions o;
    const std::array<double, 3> weights{0.2126, 0.7152, 0.0722};
    const ExtractResult r = extract_sources(&img, layout, weights, DefectReport{}, o, true);
    Fixture out;
    if (r.sources.empty()) return out;
    out.sun = r.sources[0].light;
    LightsDocument doc;
    doc.lights.push_back(out.sun);
    Light baked = out.sun;
    baked.baked = true;
    doc.lights.push_back(baked);
    out.scene.map_path = "maps/cut map.exr";
    out.scene.width = kW;
    out.scene.height = kH;
    out.scene.nits_per_unit = 179.0;
    out.scene.nits_rule = "default-179";
    export_lights(doc, &out.scene);
    return out;
  }();
  return f;
}

ExportScene scene_in(LayoutKind layout) {
  ExportScene s = fixture().scene;
  s.layout = layout;
  return s;
}

// The extracted light is the pixel's own direction (one pixel: its centroid is its centre).
// Tolerance: the writers print shortest round-trip decimals; 1e-9 is far inside a pixel.
constexpr double kTol = 1e-9;

TEST(ExportScene, LightsSkipBakedAndKeepTheirUnits) {
  const Fixture& f = fixture();
  ASSERT_EQ(f.scene.lights.size(), 1u);
  EXPECT_EQ(f.scene.baked_lights, 1);
  EXPECT_LT((f.scene.lights[0].direction - sun_direction()).length(), 1e-6);
  EXPECT_EQ(f.scene.lights[0].illuminance_lux, f.sun.illuminance_lux);
}

TEST(ExportScene, MapPathIsRelativeToTheScene) {
  EXPECT_EQ(map_path_from("out/rig.xml", "out/cut.exr"), "cut.exr");
  EXPECT_EQ(map_path_from("out/sub/rig.xml", "maps/cut.exr"), "../../maps/cut.exr");
  EXPECT_EQ(map_path_from("rig.xml", "cut.exr"), "cut.exr");
}

TEST(ExportTargets, NamesExtensionsAndLayouts) {
  for (ExportTarget t : {ExportTarget::kMitsuba, ExportTarget::kBlender, ExportTarget::kUsd,
                         ExportTarget::kGltf, ExportTarget::kPbrt})
    EXPECT_EQ(parse_export_target(export_target_name(t)), t);
  EXPECT_THROW(parse_export_target("maya"), UsageError);
  EXPECT_EQ(export_extension(ExportTarget::kUsd), ".usda");
  EXPECT_EQ(export_map_layout(ExportTarget::kPbrt), LayoutKind::kEqualArea);
  EXPECT_THROW(write_pbrt(scene_in(LayoutKind::kLatLong)), UsageError);
  EXPECT_THROW(write_mitsuba(scene_in(LayoutKind::kEqualArea)), UsageError);
}

TEST(ExportDirection, Mitsuba) {
  const ExportText e = write_mitsuba(scene_in(LayoutKind::kLatLong));
  // directional: `direction` is where the light travels.
  const std::vector<double> v =
      numbers(find(e.text, R"re(<vector name="direction" ([^/]*)/>)re"));
  ASSERT_EQ(v.size(), 3u) << e.text;
  EXPECT_LT((Vec3(-v[0], -v[1], -v[2]) - sun_direction()).length(), kTol);
  // envmap: local direction of image point (u, v) is (sin 2πu sin θ, cos θ, −cos 2πu sin θ),
  // θ = πv (Mitsuba's envmap.cpp inverted), then to_world, here a rotation about +Y.
  ASSERT_NE(e.text.find(R"(<rotate y="1" angle="180"/>)"), std::string::npos);
  const double a = 2 * kPi * sun_u(), th = kPi * sun_v();
  const Vec3 local(std::sin(a) * std::sin(th), std::cos(th), -std::cos(a) * std::sin(th));
  const Vec3 world(-local.x, local.y, -local.z);  // 180° about +Y
  EXPECT_LT((world - sun_direction()).length(), 1e-12);
  const std::vector<double> irr = numbers(find(e.text, R"re(<rgb name="irradiance" value="([^"]*)")re"));
  ASSERT_EQ(irr.size(), 3u);
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(irr[c], fixture().sun.rgb_irradiance[c]);
  EXPECT_NE(e.text.find(R"(value="maps/cut map.exr")"), std::string::npos);
}

TEST(ExportDirection, Blender) {
  const ExportText e = write_blender(scene_in(LayoutKind::kLatLong));
  const std::string tuple = find(e.text, R"(LIGHTS = \[\n    \(("sun".*)\),\n\])");
  const std::vector<double> v = numbers(tuple);
  ASSERT_EQ(v.size(), 9u) << e.text;  // strength, colour ×3, angle, quaternion ×4
  // A Sun shines along its local −Z; Blender is Z up: its (x, y, z) is our (x, −z, y).
  const Vec3 travel_b = rotate(v[5], v[6], v[7], v[8], Vec3(0, 0, -1));
  const Vec3 travel(travel_b.x, travel_b.z, -travel_b.y);
  EXPECT_LT((-travel - sun_direction()).length(), kTol);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(v[0] * v[1 + c], fixture().sun.rgb_irradiance[c], 1e-9 * v[0]);
  EXPECT_NEAR(v[4], 2 * fixture().sun.angular_radius_deg * kPi / 180, 1e-15);
  // Environment Texture: the image point (u, v from the bottom) is seen along
  // (cos e cos α, cos e sin α, sin e), α = 2π(½ − u), e = π(v − ½), of the lookup vector, which
  // the Mapping node (Point, rotation Z −90°) makes from the world direction w: lookup = Rz(−90°) w.
  ASSERT_NE(e.text.find("math.radians(-90.0)"), std::string::npos);
  const double al = 2 * kPi * (0.5 - sun_u()), el = kPi * ((1 - sun_v()) - 0.5);
  const Vec3 lookup(std::cos(el) * std::cos(al), std::cos(el) * std::sin(al), std::sin(el));
  const Vec3 w(-lookup.y, lookup.x, lookup.z);  // Rz(+90°) lookup
  EXPECT_LT((Vec3(w.x, w.z, -w.y) - sun_direction()).length(), 1e-12);
}

TEST(ExportDirection, UsdDomeAndDistantLightAgree) {
  const ExportText e = write_usd(scene_in(LayoutKind::kLatLong));
  const std::vector<double> q = numbers(find(e.text, R"(quatf xformOp:orient = \(([^)]*)\))"));
  ASSERT_EQ(q.size(), 4u) << e.text;
  // DistantLight: emits along its local −Z; the stage is Y up like ours.
  const Vec3 travel = rotate(q[0], q[1], q[2], q[3], Vec3(0, 0, -1));
  EXPECT_LT((-travel - sun_direction()).length(), kTol);
  // DomeLight latlong (OpenEXR): longitude +π at the left edge to −π at the right, latitude +π/2
  // at the top; direction (sin λ cos φ, sin φ, cos λ cos φ); then rotateXYZ (0, 180, 0).
  ASSERT_NE(e.text.find("xformOp:rotateXYZ = (0, 180, 0)"), std::string::npos);
  const double lon = kPi - 2 * kPi * sun_u(), lat = kPi / 2 - kPi * sun_v();
  const Vec3 local(std::sin(lon) * std::cos(lat), std::sin(lat), std::cos(lon) * std::cos(lat));
  EXPECT_LT((Vec3(-local.x, local.y, -local.z) - (-travel)).length(), kTol);
  EXPECT_EQ(numbers(find(e.text, R"(def DistantLight[^}]*inputs:intensity = ([^\n]*))"))[0],
            fixture().sun.illuminance_lux);
  EXPECT_NE(e.text.find("bool inputs:normalize = 1"), std::string::npos);
  EXPECT_EQ(numbers(find(e.text, R"(def DomeLight[^}]*inputs:intensity = ([^\n]*))"))[0], 179.0);
}

TEST(ExportDirection, Gltf) {
  const ExportText e = write_gltf(scene_in(LayoutKind::kLatLong));
  const nlohmann::json doc = nlohmann::json::parse(e.text);
  const auto& node = doc["nodes"][0];
  const auto& r = node["rotation"];  // glTF: (x, y, z, w)
  // KHR_lights_punctual: a directional light shines along its node's −Z; glTF is Y up, right-handed.
  const Vec3 travel = rotate(r[3], r[0], r[1], r[2], Vec3(0, 0, -1));
  EXPECT_LT((-travel - sun_direction()).length(), kTol);
  const auto& light = doc["extensions"]["KHR_lights_punctual"]["lights"][node["extensions"]["KHR_lights_punctual"]["light"].get<int>()];
  EXPECT_EQ(light["type"], "directional");
  EXPECT_EQ(light["intensity"].get<double>(), fixture().sun.illuminance_lux);  // lux
  for (const auto& c : light["color"]) EXPECT_LE(c.get<double>(), 1.0);
  EXPECT_EQ(doc["scenes"][0]["extras"]["probe_environment"]["uri"], "maps/cut map.exr");
}

// pbrt-v4's EqualAreaSquareToSphere (Physically Based Rendering, 4th ed., §3.8.3).
Vec3 pbrt_square_to_sphere(double px, double py) {
  const double u = 2 * px - 1, v = 2 * py - 1, up = std::abs(u), vp = std::abs(v);
  const double sd = 1 - (up + vp), r = 1 - std::abs(sd);
  const double phi = (r == 0 ? 1 : (vp - up) / r + 1) * kPi / 4;
  const double s = r * std::sqrt(std::max(0.0, 2 - r * r));
  return Vec3(std::copysign(std::cos(phi), u) * s, std::copysign(std::sin(phi), v) * s,
              std::copysign(1 - r * r, sd));
}

// pbrt's Rotate(θ, axis): the right-handed rotation of column vectors (Rodrigues).
Vec3 rodrigues(double deg, Vec3 axis, const Vec3& v) {
  axis.normalize();
  const double t = deg * kPi / 180;
  return v * std::cos(t) + axis.cross(v) * std::sin(t) + axis * (axis.dot(v) * (1 - std::cos(t)));
}

TEST(ExportDirection, Pbrt) {
  const ExportText e = write_pbrt(scene_in(LayoutKind::kEqualArea));
  const std::vector<double> from = numbers(find(e.text, R"("point3 from" \[([^\]]*)\])"));
  ASSERT_EQ(from.size(), 3u) << e.text;
  EXPECT_LT((Vec3(from[0], from[1], from[2]) - sun_direction()).length(), kTol);  // towards it
  const std::vector<double> rot = numbers(find(e.text, R"(\n\s*Rotate ([^\n]*))"));
  ASSERT_EQ(rot.size(), 4u);
  // The sun's pixel in our equal-area map, seen by pbrt: renderFromLight(EqualAreaSquareToSphere).
  const Layout ea(LayoutKind::kEqualArea, 128, 128);
  double x, y;
  ea.image_point(sun_direction(), &x, &y);
  const Vec3 seen = rodrigues(rot[0], Vec3(rot[1], rot[2], rot[3]),
                              pbrt_square_to_sphere(x / 128, y / 128));
  EXPECT_LT((seen - sun_direction()).length(), 1e-12);
  const std::vector<double> l = numbers(find(e.text, R"("rgb L" \[([^\]]*)\])"));
  ASSERT_EQ(l.size(), 3u);
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(l[c], fixture().sun.rgb_irradiance[c]);
}

TEST(ExportText, StatesScaleFrameAndBakedLights) {
  for (ExportTarget t : {ExportTarget::kMitsuba, ExportTarget::kBlender, ExportTarget::kUsd,
                         ExportTarget::kPbrt}) {
    const ExportText e = write_export(t, scene_in(export_map_layout(t)));
    EXPECT_NE(e.text.find("1 map unit of luminance = 179 cd/m2 (rule default-179)"), std::string::npos)
        << export_target_name(t);
    EXPECT_NE(e.text.find("1 baked light(s) are in the map already"), std::string::npos);
    EXPECT_EQ(e.assumed["lights"], 1);
  }
}

}  // namespace
}  // namespace probe
