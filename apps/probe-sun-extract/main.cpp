// probe-sun-extract: find the sun and other bright sources of a probe, cut them down to the
// surrounding sky and replace them by directional lights of equal illuminance
// (man/probe-sun-extract.pod; the pipeline is in probe/pipeline/sun_extract.h, the method in
// probe/sun/extract.h).
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/pipeline/sun_extract.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  SunExtractJob job;
};

int run_extract(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  SunExtractJob& job = o.job;
  job.probe = c.probe_options();
  job.extract.threads = c.threads;
  job.command_line = cli::command_line();
  cli::ProgressBar bar(std::cerr, "probe-sun-extract", c.show_progress());
  job.probe.progress = bar.sink();
  const SunExtractResult r = run_sun_extract(job, cli::diagnostics());
  bar.end();
  const bool stdout_taken = job.output == "-" || job.lights_out == "-" || job.qa_tsv == "-";
  if (c.json) {
    cli::report_stream(stdout_taken) << json_text(sun_extract_json(job, r)) << "\n";
    return kExitOk;
  }
  if (stdout_taken && c.quiet) return kExitOk;  // the summary is a diagnostic then
  print_sun_extract(cli::report_stream(stdout_taken), r);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Find the sun and other bright sources of a light probe, cut them down to the surrounding sky "
               "and replace them by directional lights of equal illuminance.",
               "probe-sun-extract"};
  app.add_option("input", o.job.input, "Input probe (EXR, HDR, PFM, TIFF, ...; - for stdin)")->required();
  app.add_option("-o,--output", o.job.output, "The cut probe (.exr, .hdr, .pfm, .tif; - for stdout)");
  app.add_option("--lights-out", o.job.lights_out, "The lights document (probe-lights/1 JSON; - for stdout)");
  app.add_option("--qa-tsv", o.job.qa_tsv,
                 "Also probe-range's TSV header and row of the input, from this read (- for stdout); written "
                 "with an error row when the input cannot be read");
  ExtractOptions& e = o.job.extract;
  auto* pf = app.add_option("--peak-factor", e.peak_factor, "Peak threshold: this times the segment's sky level")
                 ->capture_default_str();
  auto* pn = app.add_option("--peak-nits", e.peak_nits, "Peak threshold in cd/m² (instead of --peak-factor)");
  pn->excludes(pf);
  auto* mf = app.add_option("--min-factor", e.min_factor,
                            "Least luminance of a source pixel: this times the segment's sky level")
                 ->capture_default_str();
  auto* mn = app.add_option("--min-nits", e.min_nits, "Least luminance of a source pixel in cd/m² (instead of --min-factor)");
  mn->excludes(mf);
  auto* rd = app.add_option("--radius-deg", e.radius_deg, "Maximum source radius in degrees (instead of the formula)");
  app.add_option("--radius-base-deg", e.radius_base_deg, "R0 of the radius formula (degrees)")
      ->check(CLI::Range(0.01, 90.0))
      ->capture_default_str()
      ->excludes(rd);
  app.add_option("--radius-max-deg", e.radius_max_deg, "Rmax of the radius formula (degrees)")
      ->check(CLI::Range(0.01, 90.0))
      ->capture_default_str()
      ->excludes(rd);
  app.add_option("--max-lights", e.max_lights, "Keep at most N lights, the strongest; the rest stay in the map")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--min-illuminance-lux", e.min_illuminance_lux,
                 "Leave sources weaker than this (normal illuminance, lx) in the map")
      ->capture_default_str();
  app.add_flag_callback("--all-sources", [&e] { e.sources = SourcePolicy::kAll; },
                        "Every source found becomes a light (the paper's method), not only the sun and compact, strong ones");
  app.add_option("--min-share", e.min_share,
                 "Leave compact sources other than the sun in the map below this fraction of the cut sky's horizontal illuminance")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_flag("--lower-hemisphere", e.lower_hemisphere, "Also extract sources below the horizon");
  app.add_option("--plateau-pixels", o.job.plateau_pixels,
                 "Pixels within one half-float step of the maximum that make a clipping plateau")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--float", o.job.write.float_out, "EXR: 32-bit float channels (default: the input's precision)");
  app.add_option("--compression", o.job.write.compression,
                 "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab (default: the input's when "
                 "lossless, else zip)");
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run_extract(o); });
}
