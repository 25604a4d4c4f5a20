// probe-sunpos's pipeline: the sun's topocentric position (NREL SPA, Reda & Andreas 2004) for
// each input line TIME LAT LON [ELEVATION_M [PRESSURE_HPA [TEMPERATURE_C]]] or TIME PLACE...,
// a filter in the style of GeographicLib's tools: a bad line gives "ERROR: ..." in its place
// and the run goes on.
#pragma once

#include "probe/core/diagnostics.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// The command line's words (man/probe-sunpos.pod).
struct SunposJob {
  std::vector<std::string> inputs;          // files of lines; none: standard input
  std::optional<std::string> input_string;  // lines separated by line_separator
  char line_separator = ';';
  bool place_names = false;
  std::string tz;
  std::string ambiguous = "error";
  bool true_position = false;
  bool rise_set = false;
  int precision = 5;
  std::optional<double> delta_t_s;
  double dut1_s = 0.0;
  double elevation_m = 0.0;
  std::optional<double> pressure_hpa;
  double temperature_c = 15.0;
  bool json = false;
};

// Answers every line of the inputs on `out`, in step with them. Returns 0, or 1 when a line was
// bad; throws UsageError for bad options and IoError for a missing or unreadable input.
int run_sunpos(const SunposJob& job, std::istream& standard_input, std::ostream& out, const Diagnostics& diag);

}  // namespace probe
