// probe-reconstruct: rebuild a cut probe's sun and sky from a standard or fitted sky model,
// calibrated through a sky point (man/probe-reconstruct.pod; the pipeline is in
// probe/pipeline/reconstruct.h). Place, date, time, zone and orientation are taken from the
// options or the file; the time of day and the orientation can be derived from the extracted sun.
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/pipeline/reconstruct.h"

#include <glog/logging.h>

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  ReconstructJob job;
  std::optional<std::string> lights;
};

int run_reconstruct(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  ReconstructJob& job = o.job;
  job.probe = c.probe_options(LightsFrom::kFileOrMap, o.lights);
  job.command_line = cli::command_line();
  cli::ProgressBar bar(std::cerr, "probe-reconstruct", c.show_progress());
  job.probe.progress = bar.sink();
  const ReconstructResult r = run_reconstruct(job, cli::diagnostics());
  bar.end();
  const bool stdout_taken = job.output == "-" || job.lights_out == "-";
  std::ostream& os = cli::report_stream(stdout_taken);
  if (c.json) {
    os << json_text(reconstruct_json(job, r)) << "\n";
    return kExitOk;
  }
  if (stdout_taken && c.quiet) return kExitOk;
  print_reconstruct(os, job, r);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres logs through glog: to stderr only, errors only, no log files.
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 2;
  google::InitGoogleLogging(argv[0]);
  Options o;
  CLI::App app{"Rebuild a cut probe's sun and sky from a standard or fitted sky model, calibrated through a sky point.",
               "probe-reconstruct"};
  app.add_option("input", o.job.input, "Cut probe (from probe-sun-extract)")->required();
  app.add_option("--lights", o.lights, "Lights document of the cut (default: the probe's probe:lights attribute)");
  app.add_option("-o,--output", o.job.output, "Output probe: the same pixels (sky replaced as asked), new nits per unit");
  app.add_option("--lights-out", o.job.lights_out, "Output lights document with the reconstructed sun");
  auto* pl = app.add_option("--place", o.job.place, "Where: a gazetteer place name or coordinates in any notation");
  auto* la = app.add_option("--lat", o.job.lat, "Latitude (degrees north, decimal or DMS), with --lon");
  auto* lo = app.add_option("--lon", o.job.lon, "Longitude (degrees east, decimal or DMS), with --lat");
  la->needs(lo);
  lo->needs(la);
  pl->excludes(la)->excludes(lo);
  app.add_option("--elevation-m", o.job.elevation_m, "Observer's elevation above sea level (m; default: the file's altitude attribute, else 0)");
  app.add_option("--date", o.job.date, "Local date YYYY-MM-DD (the time of day follows from the sun)");
  app.add_option("--time", o.job.time, "HH:MM[:SS] local time on --date, or ISO 8601 (Z, offset or local)");
  app.add_option("--tz", o.job.tz, "IANA time zone (default: the place's)");
  auto* mo = app.add_flag("--morning", o.job.morning, "When the time is derived: the morning crossing");
  auto* af = app.add_flag("--afternoon", o.job.afternoon, "When the time is derived: the afternoon crossing");
  mo->excludes(af);
  app.add_option("--sky", o.job.sky,
                 "Sky model: cie:1…cie:15, ies-clear, ies-partly-cloudy, fit, fit-type, or any of " + sky_spec_names())
      ->capture_default_str();
  app.add_option("--daylight", o.job.daylight, "RP-21 daylight for the sun and the model's sky: clear or partly-cloudy "
                                           "(default from the model)")
      ->check(CLI::IsMember({"clear", "partly-cloudy"}));
  auto* sp = app.add_option("--sky-point", o.job.sky_point, "Calibration point AZ,EL (map degrees) or auto")
                 ->capture_default_str();
  app.add_option("--sky-pixel", o.job.sky_pixel, "Calibration point as pixel X,Y")->excludes(sp);
  app.add_option("--scale-to", o.job.scale_to, "model: the model's absolute daylight sets the scale (the map is "
                                           "recalibrated); map: the map's nits are trusted")
      ->capture_default_str();
  app.add_option("--loss", o.job.loss, "Robust loss of the fits: cauchy or huber")->capture_default_str();
  app.add_option("--loss-scale", o.job.loss_scale, "Loss scale, in ln luminance (0.02: about 2 %)")->capture_default_str();
  app.add_option("--mask", o.job.mask, "Image of the probe's size: pixels > 0.5 in its first channel are not sky");
  app.add_option("--replace-sky", o.job.replace_sky, "none, masked (occluders and --mask) or all: sky pixels from the model")
      ->capture_default_str();
  app.add_option("--occluder-ratio", o.job.occluder_ratio, "masked: pixels below this fraction of the model are occluders")
      ->capture_default_str();
  app.add_option("--samples", o.job.samples, "Sky sample directions for calibration and fits")
      ->check(CLI::Range(100, 1000000))
      ->capture_default_str();
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run_reconstruct(o); });
}
