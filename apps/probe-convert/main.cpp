// probe-convert: HDRShop's panoramic transformations for our layouts, energy-conserving
// resampling and rotation, colour-space conversion and previews (man/probe-convert.pod; the
// pipeline is in probe/pipeline/convert.h).
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/pipeline/convert.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  ConvertJob job;
};

int convert(Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  o.job.probe = c.probe_options();
  o.job.threads = c.threads;
  cli::ProgressBar bar(std::cerr, "probe-convert", c.show_progress());
  o.job.probe.progress = bar.sink();
  const ConvertResult r = run_convert(o.job, cli::diagnostics());
  bar.end();
  if (c.json) std::cout << json_text(convert_json(o.job, r)) << "\n";
  else print_convert(std::cout, o.job, r);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Convert a light probe between layouts, sizes, rotations and colour spaces, "
               "conserving its energy; write previews.",
               "probe-convert"};
  app.add_option("input", o.job.input, "Input probe (EXR, HDR, PFM, TIFF, ...; - for stdin)")->required();
  app.add_option("-o,--output", o.job.output, "Output file (.exr, .hdr, .pfm, .tif; .png/.jpg for a preview; - for stdout)")
      ->required();
  app.add_option("--to", o.job.to, "Output layout (default: the input's)");
  app.add_option("--width", o.job.width, "Output width in pixels (height follows the layout)");
  app.add_option("--rotate-deg", o.job.rotate_deg,
                 "Turn the probe about the vertical axis: the output centre shows the input's map azimuth A");
  app.add_option("--colorspace-out", o.job.colorspace_out, "Convert pixels to this OpenColorIO colour space");
  app.add_option("--preview-exposure", o.job.preview_exposure, "Preview exposure in stops (EV)")
      ->capture_default_str();
  app.add_flag("--preview-auto-exposure", o.job.preview_auto, "Preview: expose the median luminance as mid-grey");
  app.add_flag("--float", o.job.float_out, "EXR: 32-bit float channels (default half, float if values exceed it)");
  app.add_option("--compression", o.job.compression,
                 "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab")
      ->capture_default_str();
  app.add_flag("--in-place", o.job.in_place, "Allow the output to be the input file");
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return convert(o); });
}
