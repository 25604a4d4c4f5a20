// probe-render-sphere: the reference renderer — a sphere on a ground plane lit by a probe and
// its directional lights, path traced with MIS; --validate checks the light transport against
// the exact illuminance integrals (man/probe-render-sphere.pod).
#include "tool.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/colour/preview.h"
#include "probe/render/render.h"
#include "probe/render/render_brdf.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <unistd.h>

namespace {

using namespace probe;
using json = nlohmann::ordered_json;
using cli::num;
using cli::round6;

struct Options {
  cli::CommonOptions common;
  std::string input;
  std::string lights;
  std::string output;
  std::string png;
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
};

bool valid_material(const std::string& v) {
  return v == "lambert" || v == "mirror" || v == "ggx" || v == "dielectric" || (v.rfind("table:", 0) == 0 && v.size() > 6);
}

SphereMaterial sphere_material(const std::string& name) {
  if (name.rfind("table:", 0) == 0)
    return {MaterialKind::kTable, std::make_shared<BrdfTable>(read_brdf_table(name.substr(6)))};
  return {parse_material(name), nullptr};
}

// A probe with its lights, ready to render.
struct Lit {
  std::string path;
  Image env;
  std::unique_ptr<Layout> layout;
  std::array<double, 3> weights{};
  NitsChoice nits;
  double k = 179;
  std::vector<RenderLight> lights;
  std::unique_ptr<Scene> scene;
};

std::unique_ptr<Lit> load(const Options& o, const std::string& path, const std::string& lights_path, const Lit* first) {
  const cli::CommonOptions& c = o.common;
  auto l = std::make_unique<Lit>();
  l->path = path;
  PixelCensus census;
  l->env = read_image(path, c.read_options(), &census);
  cli::report_census(path, census, l->env.meta);
  l->layout = std::make_unique<Layout>(c.resolve_layout(path, l->env.width(), l->env.height(), l->env.meta.layout));
  l->weights = probe_luminance_weights(l->env.meta, c.colorspace);
  try {
    l->nits = choose_nits(l->env.meta, c.nits_per_unit, c.calibrate_lux,
                          measure(l->env, *l->layout, l->weights).horizontal_up());
  } catch (const DataError& e) {
    throw DataError(path, e.what());
  }
  l->k = l->nits.nits_per_unit;
  // The lights: --lights (--compare-lights), else the ones the map carries (a cut or compensated
  // map's probe:lights), unless --no-lights.
  std::optional<LightsDocument> doc;
  std::string doc_name = lights_path;
  if (!lights_path.empty()) {
    doc = read_lights(lights_path);
  } else if (!o.no_lights && !l->env.meta.lights_json.empty()) {
    doc_name = path + " (probe:lights)";
    doc = parse_lights(l->env.meta.lights_json, doc_name);
    cli::info("\"" + path + "\": using the " + std::to_string(doc->lights.size()) +
              " light(s) it carries (probe:lights); --no-lights renders the map alone");
  }
  if (doc) {
    // rgb_irradiance is in the lights' probe's pixel units: expressed in this probe's units.
    const double scale = doc->probe.nits_per_unit / l->k;
    if (std::abs(scale - 1) > 1e-9)
      cli::warn("\"" + doc_name + "\": nits per unit " + num(doc->probe.nits_per_unit, 6) + " differs from the probe's " +
                num(l->k, 6) + ": lights rescaled to the probe's units");
    for (const Light& li : doc->lights) {
      if (li.baked) {
        cli::info("\"" + doc_name + "\": a baked " + li.kind + " skipped (the map holds it)");
        continue;
      }
      if (li.type != "directional") {
        cli::warn("\"" + doc_name + "\": light of type \"" + li.type + "\" ignored");
        continue;
      }
      if (o.light_disks && !(li.angular_radius_deg >= 0 && li.angular_radius_deg < 45))
        throw DataError(doc_name, "angular_radius_deg " + num(li.angular_radius_deg, 6) + " is not in [0, 45)");
      l->lights.push_back({li.direction,
                           {li.rgb_irradiance[0] * scale, li.rgb_irradiance[1] * scale, li.rgb_irradiance[2] * scale},
                           o.light_disks ? li.angular_radius_deg : 0.0});
    }
  }
  if (first && std::abs(first->k / l->k - 1) > 1e-9)
    cli::note("\"" + path + "\": nits per unit " + num(l->k, 6) + ": shown in the first probe's units");
  cli::note("\"" + path + "\": " + std::string(layout_name(l->layout->kind())) + " " + std::to_string(l->layout->width()) +
            "x" + std::to_string(l->layout->height()) + ", nits per unit " + num(l->k, 6) + " (" + l->nits.rule + "), " +
            std::to_string(l->lights.size()) + " light(s)");
  l->scene = std::make_unique<Scene>(l->env, *l->layout, l->weights, l->lights, o.s);
  return l;
}

int validate(const Options& o, const Lit& l) {
  const cli::CommonOptions& c = o.common;
  const auto& weights = l.weights;
  const double k = l.k;
  int status = kExitOk;
  // Analytic: the map's exact band integral on an upward normal plus E·max(0, n·d) of the
  // lights; both points see exactly the upper hemisphere (the sphere's top, and a ground point
  // 100 radii away towards the brightest light, where the sphere covers < 1e-5 of the sky).
  const Vec3 up(0, 1, 0);
  const double sky = measure(l.env, *l.layout, weights, up).horizontal_up();
  const auto le = l.scene->lights_irradiance(up);
  const double analytic = k * (sky + weights[0] * le[0] + weights[1] * le[1] + weights[2] * le[2]);
  Vec3 toward(1, 0, 0);
  double best = -1;
  for (const RenderLight& li : l.lights) {
    const double y = weights[0] * li.irradiance[0] + weights[1] * li.irradiance[1] + weights[2] * li.irradiance[2];
    const Vec3 h(li.direction.x, 0, li.direction.z);
    if (y > best && h.length() > 1e-6) { best = y; toward = h.normalized(); }
  }
  struct Point { const char* name; Vec3 p; };
  const Point points[] = {{"sphere-top", Vec3(0, 2, 0)}, {"ground", toward * 100.0}};
  json j;
  j["file"] = l.path;
  j["nits_per_unit"] = round6(k);
  j["nits_rule"] = l.nits.rule;
  j["samples"] = o.validate_samples;
  j["tolerance"] = o.tolerance;
  json pts = json::array();
  if (!c.json) {
    if (!o.compare.empty()) std::cout << l.path << ":\n";
    std::cout << "point        monte_carlo_lux  analytic_lux  rel_error\n";
  }
  for (const Point& pt : points) {
    const auto e = l.scene->irradiance(pt.p, up, o.validate_samples, o.s.seed + (&pt - points));
    const double mc = k * (weights[0] * e[0] + weights[1] * e[1] + weights[2] * e[2]);
    const double rel = analytic > 0 ? (mc - analytic) / analytic : (mc == 0 ? 0.0 : 1.0);
    const bool ok = std::abs(rel) <= o.tolerance;
    if (!ok) status = kExitCheckFailed;
    pts.push_back({{"point", pt.name}, {"monte_carlo_lux", round6(mc)}, {"analytic_lux", round6(analytic)},
                   {"relative_error", round6(rel)}, {"pass", ok}});
    if (!c.json) {
      std::string name = pt.name;
      name.resize(13, ' ');
      std::cout << name << num(mc, 7) << "  " << num(analytic, 7) << "  " << num(100 * rel, 3) << " %"
                << (ok ? "" : "  FAIL") << "\n";
    }
  }
  // The rig, not the estimator: a live light where the map still holds a source (a baked sun,
  // or the uncut probe given with its lights) is counted twice. Why 2° and a quarter: a sun's
  // disc and glare lie within 2° of its light; what a cut leaves there is a few per cent of it.
  json overlaps = json::array();
  for (std::size_t n = 0; n < l.lights.size(); ++n) {
    const RenderLight& li = l.lights[n];
    const double e_light = k * (weights[0] * li.irradiance[0] + weights[1] * li.irradiance[1] + weights[2] * li.irradiance[2]);
    const double e_map = k * excess_illuminance_in_cone(l.env, *l.layout, weights, li.direction, 2.0);
    if (e_light > 0.0 && e_map > 0.25 * e_light) {
      overlaps.push_back({{"light", n + 1}, {"light_lux", round6(e_light)}, {"map_lux", round6(e_map)}});
      cli::warn("\"" + l.path + "\": light " + std::to_string(n + 1) + " (" + num(e_light, 6) + " lx) lies where the map " +
                "still holds a source (" + num(e_map, 6) + " lx within 2° of it): it is counted twice (a baked or uncut map?)");
    }
  }
  j["points"] = pts;
  j["overlapping_lights"] = overlaps;
  j["pass"] = status == kExitOk;
  if (c.json) std::cout << json_text(j) << "\n";
  else if (status != kExitOk) cli::warn("\"" + l.path + "\": validation failed: relative error above " + num(100 * o.tolerance, 3) + " %");
  return status;
}

// A and B side by side in one image (B in A's units when both carry their nits per unit).
Image side_by_side(const Image& a, const Image& b, double b_scale) {
  Image img(a.width() + b.width(), a.height());
  for (int ch = 0; ch < 3; ++ch)
    for (int y = 0; y < a.height(); ++y) {
      for (int x = 0; x < a.width(); ++x) img.at(ch, x, y) = a.at(ch, x, y);
      for (int x = 0; x < b.width(); ++x) img.at(ch, a.width() + x, y) = static_cast<float>(b.at(ch, x, y) * b_scale);
    }
  img.meta.nits_per_unit = a.meta.nits_per_unit;
  img.meta.colorspace = a.meta.colorspace;
  return img;
}

// Writes the image (-o) and its preview (--png), each only if asked for; both were opened.
void write_outputs(const Options& o, const Image& img, OutputSet& outputs, AtomicOutput* out,
                   AtomicOutput* png_out) {
  if (out) {
    WriteOptions wo;
    wo.half = false;
    for (const auto& n : write_image(*out, img, wo)) cli::note("\"" + o.output + "\": " + n);
  }
  if (png_out) {
    PreviewOptions po;
    po.auto_exposure = !o.exposure_ev.has_value();
    po.exposure_ev = o.exposure_ev.value_or(0.0);
    po.colorspace = img.meta.colorspace.value_or("lin_rec709");
    po.threads = o.common.threads;
    png_out->write([&](const std::string& temp) { write_preview(temp, img, po); });
  }
  outputs.commit();
}

// --side-by-side A B: two rendered images (of the same height) in one, like --compare but
// without rendering: for renders made apart, e.g. by a Makefile.
int compose(const Options& o) {
  const cli::CommonOptions& c = o.common;
  if (!o.input.empty() || !o.compare.empty() || o.validate)
    throw UsageError("--side-by-side takes two rendered images instead of a probe (not with a probe, --compare or --validate)");
  if (o.output.empty() && o.png.empty()) throw UsageError("--side-by-side needs -o and/or --png");
  OutputSet outputs;
  AtomicOutput* out = outputs.add(o.output, "-o");
  AtomicOutput* png_out = outputs.add(o.png, "--png");
  ReadOptions ro = c.read_options();
  std::vector<Image> imgs;
  for (const std::string& path : o.side_by_side) {
    PixelCensus census;
    imgs.push_back(read_image(path, ro, &census));
    cli::report_census(path, census, imgs.back().meta);
  }
  const Image& a = imgs[0];
  const Image& b = imgs[1];
  if (a.height() != b.height())
    throw DataError(o.side_by_side[1], "is " + std::to_string(b.height()) + " pixels high, \"" + o.side_by_side[0] +
                                           "\" " + std::to_string(a.height()) + ": renders of one scene have one height");
  double scale = 1;
  if (a.meta.nits_per_unit && b.meta.nits_per_unit) scale = *b.meta.nits_per_unit / *a.meta.nits_per_unit;
  else if (a.meta.nits_per_unit || b.meta.nits_per_unit)
    cli::warn("only one image carries probe:nitsPerUnit: shown side by side unscaled");
  if (std::abs(scale - 1) > 1e-9) cli::note("\"" + o.side_by_side[1] + "\": shown in the first image's units (x" + num(scale, 6) + ")");
  Image img = side_by_side(a, b, scale);
  if (!img.meta.colorspace) img.meta.colorspace = c.colorspace ? *c.colorspace : std::string("lin_rec709");
  write_outputs(o, img, outputs, out, png_out);
  return kExitOk;
}

int run_render(Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  RenderSettings& s = o.s;
  if (!o.make_table.empty()) {
    // The generator of tabulated BRDFs: writes the table to -o and renders nothing.
    if (o.output.empty()) throw UsageError("--make-table needs -o TABLE");
    const BrdfTable t = make_brdf_table(o.make_table, s.albedo, s.roughness);
    AtomicOutput out(o.output);
    out.write([&](const std::string& temp) {
      std::ofstream f(temp, std::ios::binary);
      f << dump_brdf_table(t, "probe-render-sphere --make-table " + o.make_table + " --albedo " + num(s.albedo, 6) +
                                  " --roughness " + num(s.roughness, 6));
      f.close();
      if (!f) throw IoError(kExitIo, temp, "write failed");
    });
    out.commit();
    return kExitOk;
  }
  if (!o.side_by_side.empty()) return compose(o);
  if (o.input.empty()) throw UsageError("input is required");
  const SphereMaterial first = sphere_material(o.material);
  s.material = first.kind;
  s.table = first.table;
  if (o.extra_spheres.size() > 2) throw UsageError("--extra-sphere: at most two");
  for (const std::string& m : o.extra_spheres) s.extra_spheres.push_back(sphere_material(m));
  s.sampling = o.sampling == "bsdf" ? SamplingMode::kBsdf : SamplingMode::kMis;
  s.ground = !o.no_ground;
  s.threads = c.threads;
  check_settings(s);
  if (o.output.empty() && !o.validate) throw UsageError("give -o OUT.exr (or --validate)");
  if (!o.png.empty() && o.output.empty()) throw UsageError("--png needs -o");
  if (!(o.tolerance > 0)) throw UsageError("--tolerance must be positive");
  if (!o.compare_lights.empty() && o.compare.empty()) throw UsageError("--compare-lights needs --compare");
  if (o.validate_samples < 1000) throw UsageError("--validate-samples must be at least 1000");
  OutputSet outputs;  // every output created now: an unwritable one fails early (73)
  AtomicOutput* out = outputs.add(o.output, "-o");
  AtomicOutput* png_out = outputs.add(o.png, "--png");

  std::vector<std::unique_ptr<Lit>> lit;
  lit.push_back(load(o, o.input, o.lights, nullptr));
  if (!o.compare.empty()) lit.push_back(load(o, o.compare, o.compare_lights, lit.front().get()));
  int status = kExitOk;
  bool mirror = s.material == MaterialKind::kMirror;
  for (const SphereMaterial& m : s.extra_spheres) mirror = mirror || m.kind == MaterialKind::kMirror;
  bool delta = false;
  for (const auto& l : lit)
    for (const RenderLight& li : l->lights) delta = delta || (s.sun_radius_deg == 0 && li.radius_deg == 0);
  if (mirror && delta)
    cli::info("delta lights are not seen in a mirror (they have no size): --light-disks or --sun-radius-deg shows them");

  if (o.validate)
    for (const auto& l : lit)
      if (validate(o, *l) != kExitOk) status = kExitCheckFailed;

  if (out) {
    const bool bar = c.show_progress();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Image> imgs;
    for (std::size_t k = 0; k < lit.size(); ++k)
      imgs.push_back(lit[k]->scene->render([&](int done, int total) {
        if (bar && (done % 8 == 0 || done == total))
          std::cerr << "\rprobe-render-sphere: " << (100 * done / total) << " %"
                    << (done == total && k + 1 == lit.size() ? "\n" : "") << std::flush;
      }));
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cli::info("rendered " + std::string(lit.size() > 1 ? "2 x " : "") + std::to_string(s.width) + "x" +
              std::to_string(s.height) + " at " + std::to_string(s.spp) + " spp in " + num(secs, 3) + " s");
    // The comparison probe in the first probe's units (one luminance scale, one exposure).
    Image img = imgs.size() == 1 ? std::move(imgs.front()) : side_by_side(imgs[0], imgs[1], lit[1]->k / lit[0]->k);
    img.meta.nits_per_unit = lit[0]->k;
    img.meta.colorspace = c.colorspace ? *c.colorspace : lit[0]->env.meta.colorspace.value_or("lin_rec709");
    write_outputs(o, img, outputs, out, png_out);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Render a sphere on a ground plane lit by a probe and its directional lights (path tracing, "
               "MIS); validate the illuminance against the exact integrals.",
               "probe-render-sphere"};
  RenderSettings& s = o.s;
  app.add_option("input", o.input, "Probe (any layout; - for stdin)");
  auto* lights_opt = app.add_option("--lights", o.lights,
                 "Directional lights (probe-lights/1 JSON) added to the map (default: the ones the map carries)");
  app.add_option("--compare", o.compare,
                 "A second probe rendered beside the first in one image (-o is 2W wide), e.g. before/after extraction");
  app.add_option("--compare-lights", o.compare_lights,
                 "Directional lights of the --compare probe (default: the ones it carries)");
  app.add_flag("--no-lights", o.no_lights, "Ignore the lights a map carries (probe:lights): render the map alone")
      ->excludes(lights_opt);
  app.add_option("--side-by-side", o.side_by_side,
                 "Put two rendered images A B side by side in -o / --png (no probe, no rendering)")
      ->expected(2);
  app.add_option("-o,--output", o.output, "Rendered image (linear EXR, 32-bit float)");
  app.add_option("--png", o.png, "Also write a display preview (OCIO sRGB view)");
  app.add_option("--exposure-ev", o.exposure_ev, "Preview exposure in stops (default: auto, median to mid grey)");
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
  app.add_option("--material", o.material,
                 "Sphere material: lambert, mirror, ggx, dielectric or table:FILE (a probe-brdf/1 table)")
      ->check([](const std::string& v) {
        return valid_material(v) ? std::string() : "must be lambert, mirror, ggx, dielectric or table:FILE, not " + v;
      })
      ->capture_default_str();
  app.add_option("--extra-sphere", o.extra_spheres,
                 "Another sphere to the right of the first (repeat up to twice): lambert, mirror, ggx, dielectric or table:FILE")
      ->check([](const std::string& v) {
        return valid_material(v) ? std::string() : "must be lambert, mirror, ggx, dielectric or table:FILE, not " + v;
      })
      ->allow_extra_args(false)
      ->take_all();
  app.add_option("--make-table", o.make_table,
                 "Write a tabulated BRDF to -o instead of rendering: lambert (B = --albedo) or paint (lobe width --roughness rad)")
      ->check(CLI::IsMember({"lambert", "paint"}));
  app.add_option("--albedo", s.albedo, "Sphere albedo (Lambert) or reflectance F0 (mirror, ggx)")
      ->capture_default_str();
  app.add_option("--roughness", s.roughness, "GGX alpha (ggx, dielectric)")->capture_default_str();
  app.add_option("--ior", s.ior, "Refractive index of a dielectric sphere")->capture_default_str();
  auto* ga = app.add_option("--ground-albedo", s.ground_albedo, "Lambertian ground albedo")->capture_default_str();
  app.add_flag("--no-ground", o.no_ground, "No ground plane: the sphere floats in the map")->excludes(ga);
  auto* sr = app.add_option("--sun-radius-deg", s.sun_radius_deg,
                            "Lights as uniform disks of this angular radius (0: delta)")
                   ->capture_default_str();
  app.add_flag("--light-disks", o.light_disks,
               "Lights as uniform disks of the angular radius their lights file gives (angular_radius_deg)")
      ->excludes(sr);
  app.add_option("--sampling", o.sampling, "mis (map + BSDF sampling) or bsdf (BSDF sampling only)")
      ->check(CLI::IsMember({"mis", "bsdf"}))
      ->capture_default_str();
  bool no_split = false;
  app.add_flag("--no-map-split", no_split,
               "mis: sample the map as one distribution, even with a sun in it (default: the brightest pixels apart)")
      ->each([&](const std::string&) { s.split_map = false; });
  app.add_option("--seed", s.seed, "Random seed (images are deterministic per seed)")->capture_default_str();
  app.add_flag("--validate", o.validate,
               "Compare Monte Carlo and analytic illuminance at the sphere's top and on the ground");
  app.add_option("--tolerance", o.tolerance, "--validate: largest relative error (exit 1 above)")
      ->capture_default_str();
  app.add_option("--validate-samples", o.validate_samples, "--validate: Monte Carlo samples per point")
      ->capture_default_str();
  cli::add_probe_input_options(app, o.common, /*photometry=*/true, cli::ProbeInput::kWithoutOrientation);
  cli::add_progress_options(app, o.common);
  return cli::run(app, argc, argv, [&] { return run_render(o); });
}
