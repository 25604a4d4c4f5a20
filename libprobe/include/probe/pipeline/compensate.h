// probe-compensate's pipeline: measure the cut map's sky in one pass, decide whether its sun is
// under-estimated, scale it to the target sun : sky ratio, optionally bake it back as a disk,
// and write the lights (and the baked map).
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/io/map_write.h"
#include "probe/pipeline/report.h"
#include "probe/probe.h"
#include "probe/sun/bake.h"
#include "probe/sun/compensate.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace probe {

struct CompensateJob {
  std::string input, output, lights_out;  // output: the baked map (with bake)
  ProbeOptions probe;                     // lights_from kFileOrMap
  CompensateOptions compensate;
  std::optional<double> auto_below;       // --auto-below, into compensate.auto_below
  bool bake = false;
  std::optional<double> disk_radius_deg;  // default: the sun's
  std::optional<int> day_of_year;         // the sun's size from the Earth–Sun distance
  std::vector<std::string> command_line;
};

struct CompensateResult {
  Probe probe;
  LightsDocument doc;            // updated
  double sky_lux = 0;            // the cut map's horizontal illuminance
  Compensation comp;
  ReportJson figures;            // comp.to_json()
  ReportJson details;            // the history entry's
  std::optional<BakedDisk> baked;
  double baked_sky_lux = 0;      // the baked map's horizontal illuminance
  std::string bake_note;         // why nothing was baked
};

CompensateResult run_compensate(const CompensateJob& job, const Diagnostics& diag);

ReportJson compensate_json(const CompensateJob& job, const CompensateResult& r);
void print_compensate(std::ostream& os, const CompensateJob& job, const CompensateResult& r);

}  // namespace probe
