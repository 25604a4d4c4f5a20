// probe-render-sphere's pipeline: the reference renderer's scene (a sphere on a ground plane lit
// by a probe and its lights), --validate (the Monte Carlo illuminance against the exact
// integrals, and lights counted twice), --compare and --side-by-side (two renders in one image),
// and --make-table (tabulated BRDFs).
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/core/progress.h"
#include "probe/probe.h"
#include "probe/render/render.h"

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// The command line's words (man/probe-render-sphere.pod).
struct RenderJob {
  std::string input, lights, output, png;
  ProbeOptions probe;  // layout, colour space, photometry, reading
  std::string material = "lambert";
  std::string sampling = "mis";
  RenderSettings s;
  bool no_ground = false;
  std::optional<double> exposure_ev;
  bool validate = false;
  double tolerance = 0.01;
  long validate_samples = 1000000;
  std::string make_table;
  std::string compare;
  std::string compare_lights;
  bool no_lights = false;
  bool light_disks = false;
  std::vector<std::string> side_by_side;
  std::vector<std::string> extra_spheres;
  bool json = false;   // --validate's report as JSON
  int threads = 0;
};

// A material name --material and --extra-sphere accept: lambert, mirror, ggx, dielectric, table:FILE.
bool valid_material(const std::string& name);


// Runs the job: renders, validates or composes as asked, writing its outputs; --validate's report
// goes to `report`. Returns the exit status (1 when a validation fails). The probes' reading and
// the rendering (rows rendered, "rendering" or "rendering 1/2" with --compare) are reported to
// `progress`, if given.
int run_render_sphere(RenderJob& job, std::ostream& report, const Diagnostics& diag, const Progress& progress);

}  // namespace probe
