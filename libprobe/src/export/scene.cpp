// ExportScene's lights and the map's path (export/scene.h), and what the writers share.
#include "probe/export/scene.h"

#include "export/export_internal.h"
#include "probe/core/error.h"
#include "probe/core/number_format.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace probe {

void export_lights(const LightsDocument& doc, ExportScene* scene) {
  scene->lights.clear();
  scene->baked_lights = 0;
  for (const Light& l : doc.lights) {
    // Why: a baked disc (probe-compensate --bake) is already in the map's pixels; exporting it
    // again would count the sun twice.
    if (l.baked) {
      ++scene->baked_lights;
      continue;
    }
    scene->lights.push_back(ExportLight{l.kind, l.direction.normalized(), l.illuminance_lux,
                                        l.rgb_irradiance, l.angular_radius_deg});
  }
}

std::string map_path_from(const std::string& scene_file, const std::string& map) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::absolute(fs::path(scene_file)).parent_path().lexically_normal();
  const fs::path target = fs::absolute(fs::path(map)).lexically_normal();
  fs::path rel = target.lexically_relative(folder);
  if (rel.empty()) rel = target;
  return rel.generic_string();
}

namespace export_detail {

std::string num(double v) { return format_shortest(v == 0.0 ? 0.0 : v); }

std::array<double, 4> quaternion_from_minus_z(const Vec3& to) {
  const Vec3 a(0.0, 0.0, -1.0), b = to.normalized();
  const double c = a.dot(b);
  if (c < -1.0 + 1e-12) return {0.0, 1.0, 0.0, 0.0};  // half a turn about +X
  // Why: q = (1 + a·b, a × b), normalised, is the shortest-arc rotation taking a onto b.
  const Vec3 axis = a.cross(b);
  const double w = 1.0 + c;
  const double n = std::sqrt(w * w + axis.length2());
  return {w / n, axis.x / n, axis.y / n, axis.z / n};
}

std::array<double, 3> tint(const std::array<double, 3>& rgb, double* scale) {
  const double m = std::max({rgb[0], rgb[1], rgb[2]});
  *scale = m > 0.0 ? m : 0.0;
  if (!(m > 0.0)) return {1.0, 1.0, 1.0};
  return {rgb[0] / m, rgb[1] / m, rgb[2] / m};
}

std::string provenance(const ExportScene& scene, const std::string& target) {
  std::string s;
  s += "probe-export for " + target + ": map " + scene.map_path + " (" +
       std::string(layout_name(scene.layout)) + " " + std::to_string(scene.width) + "x" +
       std::to_string(scene.height) + ")\n";
  s += "photometric scale: 1 map unit of luminance = " + num(scene.nits_per_unit) +
       " cd/m2 (rule " + scene.nits_rule + ")\n";
  s += "frame: probe-tools world (right-handed, +Y up, the map's centre column along -Z); that "
       "column faces compass azimuth " + num(scene.orientation_deg) + " deg\n";
  s += std::to_string(scene.lights.size()) + " directional light(s)";
  if (scene.baked_lights > 0)
    s += "; " + std::to_string(scene.baked_lights) +
         " baked light(s) are in the map already and not exported";
  s += "\n";
  return s;
}

void require_layout(const ExportScene& scene, ExportTarget target) {
  if (scene.layout != export_map_layout(target)) {
    throw UsageError(std::string(export_target_name(target)) + " reads " +
                     std::string(layout_name(export_map_layout(target))) + " maps, not " +
                     std::string(layout_name(scene.layout)) +
                     " (convert it with probe-convert, or export with --copy-map)");
  }
}

}  // namespace export_detail
}  // namespace probe
