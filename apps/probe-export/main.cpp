// probe-export: hand a corrected probe and its lights to a renderer: one scene fragment for
// Mitsuba 3, Blender, USD, glTF 2.0 or pbrt-v4, in that renderer's own frame and units
// (man/probe-export.pod; the pipeline is in probe/pipeline/export.h, the writers in
// probe/export/writers.h).
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/pipeline/export.h"

#include <iostream>
#include <optional>
#include <string>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  ExportJob job;
  std::string target;
  std::optional<std::string> lights;
};

int run_export_tool(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  ExportJob& job = o.job;
  job.target = parse_export_target(o.target);
  job.probe = c.probe_options(LightsFrom::kFileOrMap, o.lights);
  cli::ProgressBar bar(std::cerr, "probe-export", c.show_progress());
  job.probe.progress = bar.sink();
  const ExportResult r = run_export(job, cli::diagnostics());
  bar.end();
  if (c.json) {
    std::cout << json_text(export_json(job, r)) << "\n";
    return kExitOk;
  }
  if (!c.quiet) print_export(std::cout, job, r);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Write a renderer's scene for a corrected probe and its lights: Mitsuba 3, Blender, USD, "
               "glTF 2.0 or pbrt-v4, in the renderer's own frame and units.",
               "probe-export"};
  app.add_option("input", o.job.input, "The map (EXR, HDR, PFM, TIFF, ...; - for stdin with --copy-map)")
      ->required();
  app.add_option("--target", o.target, "Renderer: mitsuba, blender, usd, gltf or pbrt")->required();
  app.add_option("-o,--output", o.job.output,
                 "The scene file (.xml, .py, .usda, .gltf, .pbrt); it names the map relative to itself")
      ->required();
  app.add_option("--lights", o.lights, "Lights document (probe-lights/1; default: the map's probe:lights)");
  app.add_flag("--copy-map", o.job.copy_map,
               "Write the map beside the scene as SCENE-map.exr, converted to the layout the renderer reads");
  app.add_option("--map-width", o.job.map_width, "Width of the copy in pixels (default: the input's resolution)")
      ->check(CLI::PositiveNumber);
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run_export_tool(o); });
}
