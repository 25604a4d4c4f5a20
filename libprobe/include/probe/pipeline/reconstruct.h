// probe-reconstruct's pipeline: a cut probe's sun and sky rebuilt from a standard or fitted sky
// model calibrated through a sky point (CIE S 011/E:2003 skies, IES RP-21 daylight), given or
// deriving where, when and which way the probe was taken; the report's figures.
#pragma once

#include "probe/capture/capture_context.h"
#include "probe/core/diagnostics.h"
#include "probe/pipeline/report.h"
#include "probe/probe.h"
#include "probe/reconstruct/reconstruction.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// The command line's words (man/probe-reconstruct.pod), as given.
struct ReconstructJob {
  std::string input, output, lights_out;
  ProbeOptions probe;  // lights from --lights or the map's probe:lights
  std::optional<std::string> place, lat, lon, date, time, tz;
  std::optional<double> elevation_m;
  bool morning = false, afternoon = false;
  std::string sky = "cie:12";
  std::optional<std::string> daylight;
  std::string sky_point = "auto";
  std::optional<std::string> sky_pixel;
  std::string scale_to = "model";
  std::string loss = "cauchy";
  double loss_scale = 0.02;
  std::optional<std::string> mask;
  std::string replace_sky = "none";
  double occluder_ratio = 0.8;
  int samples = 4000;
  std::vector<std::string> command_line;
};

struct ReconstructResult {
  Probe probe;
  LightsDocument doc;
  CaptureContext cap;
  ReconstructedSun sun;
  std::optional<SeenSun> seen;         // the extracted sun's, if any
  std::optional<SkyFitResult> fitted;
  SkyReconstruction sky;
  double sun_map_azimuth_deg = 0;      // the reconstructed sun's
  double sun_map_lux = 0;              // the map's sun at the probe's nits per unit
  int day_of_year = 0;
  ReportJson report;                   // the --json report without output and lights_out
};

ReconstructResult run_reconstruct(const ReconstructJob& job, const Diagnostics& diag);

ReportJson reconstruct_json(const ReconstructJob& job, const ReconstructResult& r);
void print_reconstruct(std::ostream& os, const ReconstructJob& job, const ReconstructResult& r);

}  // namespace probe
