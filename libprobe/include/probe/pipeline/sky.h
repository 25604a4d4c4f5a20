// probe-sky's pipeline: a synthetic probe from a standard sky model (CIE S 011/E:2003, IES
// RP-21, Perez) with a sun disk of exact energy, a Lambertian ground and optional capture
// defects, and its ground truth as a lights document; the sun placed by its position or by a
// place and a time (NREL SPA), which then also go into the capture metadata.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/core/progress.h"
#include "probe/pipeline/report.h"
#include "probe/sky/sky_render.h"

#include <optional>
#include <string>
#include <vector>

namespace probe {

// The command line's words (man/probe-sky.pod).
struct SkyJob {
  std::string output;
  std::optional<std::string> truth;
  std::string model = "cie:12";
  std::optional<double> sun_elevation_deg;
  std::optional<double> sun_azimuth_deg;
  std::optional<std::string> place, lat, lon, time, tz;
  std::optional<double> elevation_m;
  std::optional<double> zenith_luminance, sky_illuminance;
  std::optional<std::string> ies_sky;  // default: ies_condition_of(the model)
  std::optional<double> sun_illuminance;
  bool no_sun = false;
  std::optional<double> sun_diameter_deg;
  std::optional<int> day_of_year;
  double ground_albedo = 0.2;
  std::string layout = "latlong";
  int width = 2048;
  double nits_per_unit = 179.0;
  bool float_out = false;
  std::string compression = "zip";
  CaptureDefects defects;
  std::optional<double> orientation_deg;
  int threads = 0;
  std::vector<std::string> command_line;
  Progress progress;  // rows rendered, if given
};

struct SkyResult {
  ReportJson json;   // the truth with the output's name, layout and size
  std::string text;  // the summary
};

// Renders and writes the probe (and the truth); UsageError for options that cannot make a sky.
SkyResult run_sky(const SkyJob& job, const Diagnostics& diag);

}  // namespace probe
