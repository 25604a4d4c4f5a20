// probe-export's pipeline: read a probe and its lights, write one renderer's scene for it and,
// with copy_map, the map beside the scene in the layout that renderer reads.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/export/writers.h"
#include "probe/pipeline/report.h"
#include "probe/probe.h"

#include <iosfwd>
#include <string>

namespace probe {

struct ExportJob {
  std::string input;   // the map ("-": standard input, then copy_map is required)
  std::string output;  // the scene file
  ExportTarget target = ExportTarget::kMitsuba;
  bool copy_map = false;  // write SCENE-STEM-map.exr beside the scene (converted when needed)
  int map_width = 0;      // copy_map: the copy's width (0: the input's angular resolution)
  ProbeOptions probe;
};

struct ExportResult {
  Probe probe;
  ExportScene scene;
  ExportText text;
  std::string map_written;  // the copy's path, "" without copy_map
};

// The copy's path for a scene file: "rig.xml" → "rig-map.exr".
std::string copied_map_path(const std::string& scene_file);

// Checks the job (UsageError), creates the outputs (73 before any work), runs, commits the map
// and then the scene, which names it.
ExportResult run_export(const ExportJob& job, const Diagnostics& diag);

ReportJson export_json(const ExportJob& job, const ExportResult& r);
void print_export(std::ostream& os, const ExportJob& job, const ExportResult& r);

}  // namespace probe
