// probe-range: dynamic range, illuminance and capture defects of probes, many files per call,
// in one streaming read each (man/probe-range.pod; the pipeline is in probe/pipeline/range.h).
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/pipeline/range.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  RangeJob job;
};

int run_range(Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  if (o.job.require_dr && !(*o.job.require_dr > 0.0)) throw UsageError("--require-dr must be positive");
  o.job.probe = c.probe_options();
  o.job.json = c.json;
  o.job.threads = c.threads;
  cli::ProgressBar bar(std::cerr, "probe-range", c.show_progress());
  o.job.probe.progress = bar.sink();
  cli::ResultsOut out(bar);
  return run_probe_range(o.job, out.stream(), cli::diagnostics());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Measure the dynamic range (cd/m², 1 cd/m² floor), illuminance and capture defects of "
               "light probes.", "probe-range"};
  app.add_option("inputs", o.job.inputs, "Probes to analyse (- for stdin)")->required();
  auto* tsv = app.add_flag("--tsv", o.job.tsv, "Tab-separated rows with a header line on stdout");
  auto* rdr = app.add_option("--require-dr", o.job.require_dr,
                             "Exit 1 when a probe's dynamic range (floor 1 cd/m²) is below this");
  app.add_option("--require", o.job.require, "Exit 1 when a probe falls short of: sunny or partly-cloudy")
      ->check(CLI::IsMember({"sunny", "partly-cloudy"}))
      ->excludes(rdr);
  app.add_option("--sunny-dr", o.job.sunny_dr, "Dynamic range a probe with sun should reach")->capture_default_str();
  app.add_option("--partly-cloudy-dr", o.job.partly_cloudy_dr, "Dynamic range a partly cloudy probe should reach")
      ->capture_default_str();
  app.add_option("--plateau-pixels", o.job.plateau_pixels,
                 "Pixels within one half-float step of the maximum that make a clipping plateau")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--no-sources", o.job.no_sources,
               "Skip the source search (the sun : sky ratio): a pass of a few strips, no luminance map");
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  cli::add_progress_options(app, o.common);
  tsv->excludes(app.get_option("--json"));
  return cli::run(app, argc, argv, [&] { return run_range(o); });
}
