// Target names and the dispatch to each writer (export/writers.h).
#include "probe/export/writers.h"

#include "probe/core/error.h"

#include <array>
#include <string>

namespace probe {

namespace {

struct TargetInfo {
  ExportTarget target;
  std::string_view name;
  std::string_view extension;
};

constexpr std::array<TargetInfo, 5> kTargets{{
    {ExportTarget::kMitsuba, "mitsuba", ".xml"},
    {ExportTarget::kBlender, "blender", ".py"},
    {ExportTarget::kUsd, "usd", ".usda"},
    {ExportTarget::kGltf, "gltf", ".gltf"},
    {ExportTarget::kPbrt, "pbrt", ".pbrt"},
}};

const TargetInfo& info(ExportTarget target) {
  for (const TargetInfo& t : kTargets)
    if (t.target == target) return t;
  return kTargets[0];
}

}  // namespace

std::string_view export_target_name(ExportTarget target) { return info(target).name; }
std::string_view export_extension(ExportTarget target) { return info(target).extension; }

ExportTarget parse_export_target(std::string_view name) {
  std::string list;
  for (const TargetInfo& t : kTargets) {
    if (t.name == name) return t.target;
    list += (list.empty() ? "" : ", ") + std::string(t.name);
  }
  throw UsageError("unknown export target \"" + std::string(name) + "\"; expected one of: " + list);
}

LayoutKind export_map_layout(ExportTarget target) {
  return target == ExportTarget::kPbrt ? LayoutKind::kEqualArea : LayoutKind::kLatLong;
}

ExportText write_export(ExportTarget target, const ExportScene& scene) {
  switch (target) {
    case ExportTarget::kMitsuba: return write_mitsuba(scene);
    case ExportTarget::kBlender: return write_blender(scene);
    case ExportTarget::kUsd: return write_usd(scene);
    case ExportTarget::kGltf: return write_gltf(scene);
    case ExportTarget::kPbrt: return write_pbrt(scene);
  }
  return write_mitsuba(scene);
}

}  // namespace probe
