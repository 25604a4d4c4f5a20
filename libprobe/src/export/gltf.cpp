// glTF 2.0 (.gltf): each light as a KHR_lights_punctual directional light in lux; the map named
// in the scene's extras, since glTF has no ratified environment-light extension.
//
// Why these conventions (glTF 2.0 specification §3.4, "Coordinate System and Units": right-handed,
// +Y up; KHR_lights_punctual: a directional light shines along its node's local −Z, intensity in
// lux (lm/m²), colour linear RGB with channels in [0, 1]): our world is glTF's as it is, so a
// node's rotation only turns −Z onto the direction of travel.
#include "export/export_internal.h"
#include "probe/version.h"

#include <nlohmann/json.hpp>

namespace probe {

using namespace export_detail;

ExportText write_gltf(const ExportScene& scene) {
  require_layout(scene, ExportTarget::kGltf);
  using nlohmann::ordered_json;
  ordered_json doc;
  // glTF JSON has no comments: what other targets say in one is the asset's extras.
  doc["asset"] = {{"version", "2.0"},
                  {"generator", std::string("probe-export ") + kVersion},
                  {"extras", {{"probe_export", provenance(scene, "glTF 2.0") +
                                                   "units: lux (KHR_lights_punctual)\n"}}}};
  doc["extensionsUsed"] = ordered_json::array({"KHR_lights_punctual"});
  ordered_json lights = ordered_json::array(), nodes = ordered_json::array(),
               scene_nodes = ordered_json::array();
  int k = 0;
  for (const ExportLight& l : scene.lights) {
    double scale = 0.0;
    const std::array<double, 3> c = tint(l.rgb_irradiance, &scale);
    lights.push_back({{"name", l.kind + "_" + std::to_string(k)},
                      {"type", "directional"},
                      {"color", {c[0], c[1], c[2]}},
                      {"intensity", l.illuminance_lux},
                      {"extras", {{"angular_radius_deg", l.angular_radius_deg}}}});
    const std::array<double, 4> q = quaternion_from_minus_z(-l.direction);
    nodes.push_back({{"name", l.kind + "_" + std::to_string(k)},
                     {"rotation", {q[1], q[2], q[3], q[0]}},
                     {"extensions", {{"KHR_lights_punctual", {{"light", k}}}}}});
    scene_nodes.push_back(k);
    ++k;
  }
  ordered_json environment = {
      {"uri", scene.map_path},
      {"layout", std::string(layout_name(scene.layout))},
      {"frame", "probe-tools world = glTF's (+Y up, right-handed); the map's centre column looks "
                "along -Z"},
      {"nits_per_unit", scene.nits_per_unit},
      {"nits_rule", scene.nits_rule},
      {"orientation_deg", scene.orientation_deg},
      {"note", "glTF 2.0 has no ratified environment-light extension: a pixel's luminance times "
               "nits_per_unit is its radiance in cd/m2"}};
  doc["scene"] = 0;
  ordered_json sc = {{"name", "probe rig"}};
  if (!scene_nodes.empty()) sc["nodes"] = scene_nodes;
  sc["extras"] = {{"probe_environment", environment}, {"baked_lights", scene.baked_lights}};
  doc["scenes"] = ordered_json::array({sc});
  if (!nodes.empty()) {
    doc["nodes"] = nodes;
    doc["extensions"] = {{"KHR_lights_punctual", {{"lights", lights}}}};
  } else {
    doc.erase("extensionsUsed");
  }
  ExportText out;
  out.text = doc.dump(2) + "\n";
  out.assumed["frame"] = "glTF (+Y up, right-handed) = probe-tools world";
  out.assumed["environment_transform"] = "none (named in scenes[0].extras.probe_environment)";
  out.assumed["units"] = "lux (KHR_lights_punctual); map: pixel x nits_per_unit = cd/m2";
  out.assumed["lights"] = scene.lights.size();
  return out;
}

}  // namespace probe
