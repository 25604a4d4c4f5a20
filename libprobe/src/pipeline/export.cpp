// probe-export's pipeline (probe/pipeline/export.h).
#include "probe/pipeline/export.h"

#include "probe/core/error.h"
#include "probe/core/number_format.h"
#include "probe/core/resample.h"
#include "probe/io/image_io.h"
#include "probe/photometry/range.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <ostream>

namespace probe {

std::string copied_map_path(const std::string& scene_file) {
  std::filesystem::path p(scene_file);
  p.replace_filename(p.stem().string() + "-map.exr");
  return p.string();
}

ExportResult run_export(const ExportJob& job, const Diagnostics& diag) {
  if (job.output.empty() || job.output == "-")
    throw UsageError("-o names the scene file (it names its map relative to itself, so not -)");
  if (job.input == "-" && !job.copy_map)
    throw UsageError("a map read from standard input has no path to name: add --copy-map");
  if (job.map_width < 0) throw UsageError("--map-width must be positive");
  if (job.map_width > 0 && !job.copy_map) throw UsageError("--map-width sizes the copy: add --copy-map");
  if (same_file(job.input, job.output)) throw UsageError("the scene file is the input map", job.output);
  const std::string map_copy = job.copy_map ? copied_map_path(job.output) : "";
  if (job.copy_map && same_file(job.input, map_copy))
    throw UsageError("the map's copy would replace the input map", map_copy);
  // Both outputs are created now, so an unwritable folder fails (73) before the work.
  OutputSet outputs;
  AtomicOutput* map_out = outputs.add(map_copy, "--copy-map");
  AtomicOutput* scene_out = outputs.add(job.output, "-o");

  ExportResult r{open_probe(job.input, job.probe), {}, {}, map_copy};
  Probe& p = r.probe;
  RangeAnalysis analysis(*p.layout, p.weights, 4, false, /*statistics=*/false);
  read_probe(&p, [&](int y0, int n, const float* rr, const float* g, const float* b) {
    analysis.add_rows(y0, n, rr, g, b);
  });
  report_census(p.path, p.stream->census(), p.image.meta, diag);
  settle_nits(&p, job.probe, analysis.horizontal_units(), diag);

  const LayoutKind wanted = export_map_layout(job.target);
  ExportScene& s = r.scene;
  s.layout = p.layout->kind();
  s.width = p.width();
  s.height = p.height();
  if (job.copy_map) {
    Image map;
    if (s.layout == wanted && job.map_width == 0) {
      map = std::move(p.image);
    } else {
      int w = 0, h = 0;
      const int latlong_width = s.layout == LayoutKind::kLatLong ? s.width : 2 * std::max(s.width, s.height);
      default_size(wanted, latlong_width, &w, &h);
      if (job.map_width > 0) {
        h = wanted == LayoutKind::kLatLong ? job.map_width / 2 : job.map_width;
        w = wanted == LayoutKind::kLatLong ? 2 * h : job.map_width;
      }
      map = resample(p.image, *p.layout, Layout(wanted, w, h));
      diag.note(std::string("map converted to ") + std::string(layout_name(wanted)) + " " +
                std::to_string(w) + "x" + std::to_string(h) + " for " +
                std::string(export_target_name(job.target)));
    }
    s.layout = wanted;
    s.width = map.width();
    s.height = map.height();
    stamp(p, &map.meta);
    map.meta.layout = std::string(layout_name(wanted));
    map.meta.lights_json.clear();  // the scene carries the lights; the copy is the map alone
    write_image(*map_out, map, WriteOptions{});
    s.map_path = map_path_from(job.output, map_copy);
  } else {
    if (s.layout != wanted)
      throw UsageError(std::string(export_target_name(job.target)) + " reads " +
                       std::string(layout_name(wanted)) + " maps and this one is " +
                       std::string(layout_name(s.layout)) + ": add --copy-map to convert it", job.input);
    s.map_path = map_path_from(job.output, job.input);
  }
  s.nits_per_unit = p.nits_per_unit();
  s.nits_rule = p.nits.rule;
  s.orientation_deg = p.orientation_deg;
  if (p.lights) {
    export_lights(*p.lights, &s);
  } else {
    diag.note("no lights (neither --lights nor the map's probe:lights): the map alone is exported");
  }
  if (s.baked_lights > 0)
    diag.note(std::to_string(s.baked_lights) + " baked light(s) are in the map already: not exported");
  r.text = write_export(job.target, s);
  scene_out->write([&](const std::string& temp) {
    std::ofstream f(temp, std::ios::binary);
    f << r.text.text;
    f.close();
    if (!f) throw IoError(kExitIo, temp, "cannot write the scene");
  });
  outputs.commit();  // the map first: the scene names it
  return r;
}

ReportJson export_json(const ExportJob& job, const ExportResult& r) {
  ReportJson j;
  j["file"] = job.input;
  j["target"] = std::string(export_target_name(job.target));
  j["scene"] = job.output;
  j["map"] = r.scene.map_path;
  j["map_written"] = r.map_written;
  j["map_layout"] = std::string(layout_name(r.scene.layout));
  add_probe_keys(&j, r.probe);
  j["lights"] = r.scene.lights.size();
  j["baked_lights"] = r.scene.baked_lights;
  for (const auto& [k, v] : r.text.assumed.items())
    if (k != "lights") j[k] = v;
  return j;
}

void print_export(std::ostream& os, const ExportJob& job, const ExportResult& r) {
  os << probe_heading(r.probe) << ")\n";
  os << "  " << job.output << " (" << export_target_name(job.target) << "): map " << r.scene.map_path
     << (r.map_written.empty() ? "" : " (written)") << ", " << r.scene.lights.size() << " light(s)";
  if (r.scene.baked_lights > 0) os << ", " << r.scene.baked_lights << " baked (in the map)";
  os << "\n  frame: " << r.text.assumed.value("frame", "") << "\n  environment transform: "
     << r.text.assumed.value("environment_transform", "") << "\n  units: "
     << r.text.assumed.value("units", "") << "\n";
}

}  // namespace probe
