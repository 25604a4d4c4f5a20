// What a renderer needs of a corrected probe, in our world frame (docs/conventions.md): its map (named as
// the scene file should name it), layout, photometric scale and orientation, and its live lights.
// Invariant: no baked light is in `lights` (a baked disc is in the map already).
#pragma once

#include "probe/core/layout.h"
#include "probe/photometry/lights.h"

#include <array>
#include <string>
#include <vector>

namespace probe {

struct ExportLight {
  std::string kind;                      // "sun" or "bright-source"
  Vec3 direction{0.0, 1.0, 0.0};         // unit, towards the light (world frame)
  double illuminance_lux = 0.0;          // on a surface facing the light
  std::array<double, 3> rgb_irradiance{};  // map units × sr, on a surface facing the light
  double angular_radius_deg = 0.0;       // 0: a point-like source
};

struct ExportScene {
  std::string map_path;  // relative to the scene file's folder, '/' separated
  LayoutKind layout = LayoutKind::kLatLong;
  int width = 0, height = 0;
  double nits_per_unit = 179.0;  // cd/m² per unit of pixel luminance
  std::string nits_rule;
  double orientation_deg = 0.0;  // compass azimuth of the map's centre column
  std::vector<ExportLight> lights;
  int baked_lights = 0;  // lights of the document already in the map, not exported
};

// The live lights of doc, and how many were baked (skipped).
void export_lights(const LightsDocument& doc, ExportScene* scene);

// map as a path relative to the folder of scene_file (both as given; made absolute against the
// current directory first), with '/' separators.
std::string map_path_from(const std::string& scene_file, const std::string& map);

}  // namespace probe
