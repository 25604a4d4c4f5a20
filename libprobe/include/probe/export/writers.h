// One writer per renderer: the scene fragment that puts an ExportScene into that renderer's own
// conventions, as text, and what it assumed. Pure functions: no files are read or written.
#pragma once

#include "probe/export/scene.h"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace probe {

enum class ExportTarget { kMitsuba, kBlender, kUsd, kGltf, kPbrt };

// Names on the command line: mitsuba, blender, usd, gltf, pbrt. parse_export_target throws
// UsageError naming the accepted values.
std::string_view export_target_name(ExportTarget target);
ExportTarget parse_export_target(std::string_view name);
// The scene file's extension (".xml", ".py", ".usda", ".gltf", ".pbrt").
std::string_view export_extension(ExportTarget target);
// The map layout the target reads: equal-area for pbrt-v4, lat-long for the others.
LayoutKind export_map_layout(ExportTarget target);

struct ExportText {
  std::string text;
  // What the text assumed, for reports: "frame" (how our world sits in the target's),
  // "environment_transform", "units", "lights" (count).
  nlohmann::ordered_json assumed = nlohmann::ordered_json::object();
};

// Each throws UsageError when scene.layout is not export_map_layout(its target).
ExportText write_mitsuba(const ExportScene& scene);
ExportText write_blender(const ExportScene& scene);
ExportText write_usd(const ExportScene& scene);
ExportText write_gltf(const ExportScene& scene);
ExportText write_pbrt(const ExportScene& scene);
ExportText write_export(ExportTarget target, const ExportScene& scene);

}  // namespace probe
