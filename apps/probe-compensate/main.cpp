// probe-compensate: correct an under-estimated sun against the sky of the cut map, with a fixed
// sun : sky ratio or a sky model's altitude-dependent one (man/probe-compensate.pod; the
// pipeline is in probe/pipeline/compensate.h, the decision and the scaling in
// probe/sun/compensate.h, the disk in probe/sun/bake.h).
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/pipeline/compensate.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  CompensateJob job;
  std::optional<std::string> lights;
  std::optional<double> ratio;
  std::optional<std::string> ratio_model;
  std::string mode = "auto";
  std::optional<int> light;
};

int run_compensate(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  CompensateJob& job = o.job;
  CompensateOptions& co = job.compensate;
  co.mode = parse_compensate_mode(o.mode);
  co.ratio.fixed = o.ratio;
  if (o.ratio_model) co.ratio.model = parse_ratio_model(*o.ratio_model);
  co.ratio.day_of_year = job.day_of_year;
  if (o.light) co.light = *o.light - 1;
  job.probe = c.probe_options(LightsFrom::kFileOrMap, o.lights);
  job.command_line = cli::command_line();
  cli::ProgressBar bar(std::cerr, "probe-compensate", c.show_progress());
  job.probe.progress = bar.sink();
  const CompensateResult r = run_compensate(job, cli::diagnostics());
  bar.end();
  const bool stdout_taken = job.output == "-" || job.lights_out == "-";
  if (c.json) {
    cli::report_stream(stdout_taken) << json_text(compensate_json(job, r)) << "\n";
    return kExitOk;
  }
  if (stdout_taken && c.quiet) return kExitOk;
  print_compensate(cli::report_stream(stdout_taken), job, r);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Correct an under-estimated sun of a cut probe against its sky: scale the sun light so that its "
               "horizontal illuminance is R times the sky's, R fixed or from a sky model at the sun's altitude.",
               "probe-compensate"};
  app.add_option("input", o.job.input, "The cut map from probe-sun-extract -o (- for stdin)")->required();
  app.add_option("--lights", o.lights,
                 "The lights document from probe-sun-extract --lights-out (default: the map's probe:lights)");
  app.add_option("--lights-out", o.job.lights_out, "The updated lights document (probe-lights/1 JSON; - for stdout)");
  auto* ra = app.add_option("--ratio", o.ratio, "Fixed target sun : sky horizontal illuminance ratio (the paper: 4)");
  app.add_option("--ratio-model", o.ratio_model,
                 "Target ratio from a sky model at the sun's altitude: " + ratio_model_names() + " (default ies-clear)")
      ->excludes(ra);
  app.add_option("--mode", o.mode, "auto (compensate an under-estimated sun), force, or off (report only)")
      ->capture_default_str();
  app.add_option("--light", o.light, "Compensate light N (1-based, as probe-sun-extract lists them) instead of the sun")
      ->check(CLI::PositiveNumber);
  app.add_option("--auto-below", o.job.auto_below,
                 "auto: the sun is under-estimated when its ratio is below this times the target (default 0.5)");
  app.add_option("--day-of-year", o.job.day_of_year,
                 "Day of year (1-366): E_xt of the IES models and the baked sun's size from the Earth-Sun distance")
      ->check(CLI::Range(1, 366));
  auto* bk = app.add_flag("--bake", o.job.bake, "Put the sun back into the map as a disk (with -o)");
  auto* out = app.add_option("-o,--output", o.job.output, "The baked map (.exr, .hdr, .pfm, .tif; - for stdout), with --bake");
  bk->needs(out);
  out->needs(bk);
  app.add_option("--disk-radius-deg", o.job.disk_radius_deg,
                 "Angular radius of the baked disk (default: the sun's, 0.2665 at mean distance)")
      ->needs(bk);
  cli::add_probe_input_options(app, o.common, /*photometry=*/false);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run_compensate(o); });
}
