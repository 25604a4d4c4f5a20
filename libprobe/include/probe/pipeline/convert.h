// probe-convert's pipeline: HDRShop's panoramic transformations between our layouts, with
// energy-conserving resampling and rotation, colour-space conversion and previews; the
// horizontal illuminance before and after, which a conversion must keep.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/pipeline/report.h"
#include "probe/probe.h"

#include <iosfwd>
#include <optional>
#include <string>

namespace probe {

struct ConvertJob {
  std::string input, output;
  ProbeOptions probe;
  std::optional<std::string> to;  // the output layout
  std::optional<int> width;
  double rotate_deg = 0.0;
  std::optional<std::string> colorspace_out;
  double preview_exposure = 0.0;
  bool preview_auto = false;
  bool float_out = false;
  std::string compression = "zip";
  bool in_place = false;
  int threads = 0;
};

struct ConvertResult {
  Probe probe;                     // the input (its image moved into the output)
  LayoutKind to{};
  double orientation_out_deg = 0;
  double horizontal_lux_in = 0, horizontal_lux_out = 0, energy_ratio = 1;
  int width = 0, height = 0;       // the output's
};

ConvertResult run_convert(const ConvertJob& job, const Diagnostics& diag);

ReportJson convert_json(const ConvertJob& job, const ConvertResult& r);
void print_convert(std::ostream& os, const ConvertJob& job, const ConvertResult& r);

}  // namespace probe
