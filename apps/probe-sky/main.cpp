// probe-sky: synthetic probes from standard sky models with a sun disk of exact energy, a
// Lambertian ground and optional capture defects, with their ground truth (man/probe-sky.pod;
// the pipeline is in probe/pipeline/sky.h). The sun is placed by its elevation and azimuth, or by
// a place and a time (NREL SPA), which then also go into the output's capture metadata.
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/pipeline/sky.h"
#include "probe/sky/sky_model.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  SkyJob job;
};

int run(Options& o) {
  cli::set_verbosity(o.common.quiet, o.common.verbose);
  o.job.command_line = cli::command_line();
  cli::ProgressBar bar(std::cerr, "probe-sky", o.common.show_progress());
  o.job.progress = bar.sink();
  const SkyResult r = run_sky(o.job, cli::diagnostics());
  bar.end();
  if (o.common.json) std::cout << json_text(r.json) << "\n";
  else std::cout << r.text;
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Render a standard sky model with a sun disk of exact energy, a ground and optional capture "
               "defects into a probe, with its ground truth.", "probe-sky"};
  app.add_option("-o,--output", o.job.output, "Output probe (.exr, .hdr, .pfm, .tif)")->required();
  app.add_option("--truth", o.job.truth, "Write the ground truth as a lights document (JSON)");
  app.add_option("--model", o.job.model, "Sky model: " + sky_spec_names())->capture_default_str();
  auto* se = app.add_option("--sun-elevation", o.job.sun_elevation_deg, "Solar elevation (degrees), or give --place and --time");
  auto* sa = app.add_option("--sun-azimuth", o.job.sun_azimuth_deg,
                            "Solar compass azimuth (degrees clockwise from north; default 180)");
  auto* pl = app.add_option("--place", o.job.place, "Where: a gazetteer place name or coordinates in any notation");
  auto* la = app.add_option("--lat", o.job.lat, "Latitude (degrees north, decimal or DMS), with --lon");
  auto* lo = app.add_option("--lon", o.job.lon, "Longitude (degrees east, decimal or DMS), with --lat");
  app.add_option("--elevation-m", o.job.elevation_m, "Observer's elevation above sea level (m; default 0)");
  auto* ti = app.add_option("--time", o.job.time,
                            "When: ISO 8601 with Z or an offset, or local time in --tz or the place's zone");
  app.add_option("--tz", o.job.tz, "IANA time zone of a local --time (default: the place's)");
  la->needs(lo);
  lo->needs(la);
  pl->excludes(la)->excludes(lo);
  for (auto* by_time : {pl, la, lo, ti}) {
    se->excludes(by_time);
    sa->excludes(by_time);
  }
  auto* zl = app.add_option("--zenith-luminance", o.job.zenith_luminance, "Sky scale: zenith luminance (cd/m²)");
  auto* si = app.add_option("--sky-illuminance", o.job.sky_illuminance, "Sky scale: horizontal sky illuminance (lx)");
  zl->excludes(si);
  app.add_option("--ies-sky", o.job.ies_sky,
                 "IES RP-21 condition for the default scales: clear, partly-cloudy or overcast (default: the model's type)")
      ->check(CLI::IsMember({"clear", "partly-cloudy", "overcast"}));
  auto* su = app.add_option("--sun-illuminance", o.job.sun_illuminance, "Direct normal illuminance of the sun (lx)");
  app.add_flag("--no-sun", o.job.no_sun, "No sun disk")->excludes(su);
  auto* sd = app.add_option("--sun-diameter-deg", o.job.sun_diameter_deg, "Angular diameter of the sun (default 0.533)");
  app.add_option("--day-of-year", o.job.day_of_year, "Day of year (1-366): the sun's size and E_xt from the Earth-Sun distance")
      ->check(CLI::Range(1, 366))
      ->excludes(sd)
      ->excludes(ti);
  app.add_option("--ground-albedo", o.job.ground_albedo, "Lambertian ground albedo, lit by sun and sky")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--to", o.job.layout, "Output layout")->capture_default_str();
  app.add_option("--width", o.job.width, "Width of the equivalent lat-long map (cube faces W/4, balls W/2)")
      ->check(CLI::Range(8, 65536))
      ->capture_default_str();
  app.add_option("--nits-per-unit", o.job.nits_per_unit, "cd/m² per unit of pixel value (written as probe:nitsPerUnit)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--float", o.job.float_out, "EXR: 32-bit float channels (default half: the storage defect)");
  app.add_option("--compression", o.job.compression, "EXR compression")->capture_default_str();
  app.add_option("--sun-scale", o.job.defects.sun_scale, "Defect: the sun's energy times this (under-exposure)")
      ->capture_default_str();
  app.add_option("--exposure-ev", o.job.defects.exposure_ev, "Defect: the whole map times 2^EV")->capture_default_str();
  app.add_option("--noise", o.job.defects.noise_sigma, "Defect: relative Gaussian sensor noise per channel")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--clip", o.job.defects.clip_max, "Defect: clip channels at this pixel value (camera maximum)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--buildings-deg", o.job.defects.buildings_deg, "Defect: a skyline of buildings up to this elevation")
      ->check(CLI::Range(0.0, 89.0));
  app.add_option("--trees", o.job.defects.trees_fraction, "Defect: foliage hiding about this fraction of the low sky")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", o.job.defects.seed, "Seed of the noise, skyline and foliage")->capture_default_str();
  cli::add_report_options(app, o.common);
  app.add_option("--orientation", o.job.orientation_deg,
                 "Compass azimuth the map centre faces (default 0: north)");
  cli::add_threads_option(app, o.job.threads);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run(o); });
}
