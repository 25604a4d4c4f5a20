// probe-render-sphere: the reference renderer — a sphere on a ground plane lit by a probe and
// its directional lights, path traced with MIS; --validate checks the light transport against
// the exact illuminance integrals (man/probe-render-sphere.pod; the pipeline is in
// probe/pipeline/render_sphere.h, the renderer in probe/render/render.h).
#include "progress_bar.h"
#include "tool.h"

#include "probe/core/error.h"
#include "probe/pipeline/render_sphere.h"

#include <iostream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  RenderJob job;
};

int run_render(Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  o.job.probe = c.probe_options();
  o.job.json = c.json;
  o.job.threads = c.threads;
  cli::ProgressBar bar(std::cerr, "probe-render-sphere", c.show_progress());
  o.job.probe.progress = bar.sink();
  cli::ResultsOut out(bar);
  return run_render_sphere(o.job, out.stream(), cli::diagnostics(), o.job.probe.progress);
}

// A material --material and --extra-sphere accept.
std::string check_material(const std::string& v) {
  return valid_material(v) ? std::string() : "must be lambert, mirror, ggx, dielectric or table:FILE, not " + v;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Render a sphere on a ground plane lit by a probe and its directional lights (path tracing, "
               "MIS); validate the illuminance against the exact integrals.",
               "probe-render-sphere"};
  RenderSettings& s = o.job.s;
  app.add_option("input", o.job.input, "Probe (any layout; - for stdin)");
  auto* lights_opt = app.add_option("--lights", o.job.lights,
                 "Directional lights (probe-lights/1 JSON) added to the map (default: the ones the map carries)");
  app.add_option("--compare", o.job.compare,
                 "A second probe rendered beside the first in one image (-o is 2W wide), e.g. before/after extraction");
  app.add_option("--compare-lights", o.job.compare_lights,
                 "Directional lights of the --compare probe (default: the ones it carries)");
  app.add_flag("--no-lights", o.job.no_lights, "Ignore the lights a map carries (probe:lights): render the map alone")
      ->excludes(lights_opt);
  app.add_option("--side-by-side", o.job.side_by_side,
                 "Put two rendered images A B side by side in -o / --png (no probe, no rendering)")
      ->expected(2);
  app.add_option("-o,--output", o.job.output, "Rendered image (linear EXR, 32-bit float)");
  app.add_option("--png", o.job.png, "Also write a display preview (OCIO sRGB view)");
  app.add_option("--exposure-ev", o.job.exposure_ev, "Preview exposure in stops (default: auto, median to mid grey)");
  app.add_option("--width", s.width, "Image width")->capture_default_str();
  app.add_option("--height", s.height, "Image height")->capture_default_str();
  app.add_option("--spp", s.spp, "Samples per pixel")->capture_default_str();
  app.add_option("--max-depth", s.max_depth, "Path vertices after the camera (1: direct light only)")
      ->capture_default_str();
  app.add_option("--fov-deg", s.fov_deg, "Vertical field of view (degrees)")->capture_default_str();
  app.add_option("--distance", s.distance, "Camera distance from the sphere's centre (sphere radii)")
      ->capture_default_str();
  app.add_option("--camera-elevation-deg", s.camera_elevation_deg, "Camera elevation seen from the sphere")
      ->capture_default_str();
  app.add_option("--camera-azimuth-deg", s.camera_azimuth_deg, "Camera map azimuth seen from the sphere")
      ->capture_default_str();
  app.add_option("--material", o.job.material,
                 "Sphere material: lambert, mirror, ggx, dielectric or table:FILE (a probe-brdf/1 table)")
      ->check(check_material)
      ->capture_default_str();
  app.add_option("--extra-sphere", o.job.extra_spheres,
                 "Another sphere to the right of the first (repeat up to twice): lambert, mirror, ggx, dielectric or table:FILE")
      ->check(check_material)
      ->allow_extra_args(false)
      ->take_all();
  app.add_option("--make-table", o.job.make_table,
                 "Write a tabulated BRDF to -o instead of rendering: lambert (B = --albedo) or paint (lobe width --roughness rad)")
      ->check(CLI::IsMember({"lambert", "paint"}));
  app.add_option("--albedo", s.albedo, "Sphere albedo (Lambert) or reflectance F0 (mirror, ggx)")
      ->capture_default_str();
  app.add_option("--roughness", s.roughness, "GGX alpha (ggx, dielectric)")->capture_default_str();
  app.add_option("--ior", s.ior, "Refractive index of a dielectric sphere")->capture_default_str();
  auto* ga = app.add_option("--ground-albedo", s.ground_albedo, "Lambertian ground albedo")->capture_default_str();
  app.add_flag("--no-ground", o.job.no_ground, "No ground plane: the sphere floats in the map")->excludes(ga);
  auto* sr = app.add_option("--sun-radius-deg", s.sun_radius_deg,
                            "Lights as uniform disks of this angular radius (0: delta)")
                   ->capture_default_str();
  app.add_flag("--light-disks", o.job.light_disks,
               "Lights as uniform disks of the angular radius their lights file gives (angular_radius_deg)")
      ->excludes(sr);
  app.add_option("--sampling", o.job.sampling, "mis (map + BSDF sampling) or bsdf (BSDF sampling only)")
      ->check(CLI::IsMember({"mis", "bsdf"}))
      ->capture_default_str();
  bool no_split = false;
  app.add_flag("--no-map-split", no_split,
               "mis: sample the map as one distribution, even with a sun in it (default: the brightest pixels apart)")
      ->each([&](const std::string&) { s.split_map = false; });
  app.add_option("--seed", s.seed, "Random seed (images are deterministic per seed)")->capture_default_str();
  app.add_flag("--validate", o.job.validate,
               "Compare Monte Carlo and analytic illuminance at the sphere's top and on the ground");
  app.add_option("--tolerance", o.job.tolerance, "--validate: largest relative error (exit 1 above)")
      ->capture_default_str();
  app.add_option("--validate-samples", o.job.validate_samples, "--validate: Monte Carlo samples per point")
      ->capture_default_str();
  cli::add_probe_input_options(app, o.common, /*photometry=*/true, cli::ProbeInput::kWithoutOrientation);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run_render(o); });
}
