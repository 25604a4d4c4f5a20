// probe-sunpos: the sun's topocentric position (NREL SPA) for each input line, a filter in the
// style of GeographicLib's tools: a bad line gives "ERROR: ..." in its place and the run goes on
// (man/probe-sunpos.pod; the pipeline is in probe/pipeline/sunpos.h).
#include "tool.h"

#include "probe/pipeline/sunpos.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  SunposJob job;
  bool verbose = false;
};

int run(const Options& o) {
  cli::set_verbosity(false, o.verbose);
  return run_sunpos(o.job, std::cin, std::cout, cli::diagnostics());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"The sun's position (NREL SPA) for each line TIME LAT LON [ELEVATION_M [PRESSURE_HPA "
               "[TEMPERATURE_C]]] (or TIME PLACE... with --place-names): ZENITH_DEG AZIMUTH_DEG.",
               "probe-sunpos"};
  app.add_option("inputs", o.job.inputs, "Files of input lines (default: standard input; - for it)");
  app.add_option("--input-string", o.job.input_string, "Read the input lines from this string (';' separates lines)");
  app.add_option("--line-separator", o.job.line_separator, "The line separator of --input-string")->capture_default_str();
  app.add_flag("--place-names", o.job.place_names, "Lines are TIME PLACE...: a place name or coordinates in any notation");
  app.add_option("--tz", o.job.tz, "IANA time zone for local times (default: the place's zone with --place-names)");
  app.add_option("--ambiguous", o.job.ambiguous, "A local time that happens twice: error, earliest or latest")
      ->check(CLI::IsMember({"error", "earliest", "latest"}))
      ->capture_default_str();
  app.add_flag("--true", o.job.true_position, "Geometric position (no refraction) instead of the apparent one");
  app.add_flag("--rise-set", o.job.rise_set, "Append SUNRISE TRANSIT SUNSET (UTC, - when the sun does not rise or set)");
  app.add_option("-p,--precision", o.job.precision, "Decimals of the angles")->capture_default_str();
  app.add_option("--delta-t", o.job.delta_t_s, "TT - UT1 in seconds (default: the Espenak-Meeus model)");
  app.add_option("--dut1", o.job.dut1_s, "UT1 - UTC in seconds")->capture_default_str();
  app.add_option("--elevation", o.job.elevation_m, "Elevation in metres when a line gives none")->capture_default_str();
  app.add_option("--pressure", o.job.pressure_hpa,
                 "Air pressure in hPa when a line gives none (default: the standard atmosphere's at the elevation)");
  app.add_option("--temperature", o.job.temperature_c, "Air temperature in °C when a line gives none")
      ->capture_default_str();
  app.add_flag("--json", o.job.json, "One JSON object per line with every field");
  app.add_flag("-v,--verbose", o.verbose, "Notes on standard error (resolved places, bad lines)");
  return cli::run(app, argc, argv, [&] { return run(o); });
}
