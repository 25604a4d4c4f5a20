// probe-compensate: correct an under-estimated sun against the sky of the cut map, with a fixed
// sun : sky ratio or a sky model's altitude-dependent one (man/probe-compensate.pod; the
// decision and the scaling are in probe/sun/compensate.h, the disk in probe/sun/bake.h).
#include "tool.h"

#include "probe/sun/bake.h"
#include "probe/sun/compensate.h"
#include "probe/sky/daylight.h"
#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/core/json_text.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

namespace {

using namespace probe;
using json = nlohmann::ordered_json;
using cli::num;
using cli::round6;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Options {
  cli::CommonOptions common;
  std::string input;
  std::optional<std::string> lights;
  std::string lights_out;
  std::string output;
  bool bake = false;
  std::optional<double> ratio;
  std::optional<std::string> ratio_model;
  std::string mode = "auto";
  std::optional<int> light;
  std::optional<double> auto_below;
  std::optional<int> day_of_year;
  std::optional<double> disk_radius_deg;
};

// The lights document and where it came from: --lights, or the map's probe:lights attribute.
LightsDocument load_lights(const Options& o, const ImageMeta& meta, std::string* name) {
  if (o.lights) {
    *name = *o.lights;
    return read_lights(*o.lights);
  }
  *name = o.input + " (probe:lights)";
  if (meta.lights_json.empty())
    throw UsageError("no lights: give --lights FILE, or a cut map that carries its lights (probe:lights)", o.input);
  return parse_lights(meta.lights_json, *name);
}

// The document must describe this map: same layout, size and nits per unit.
void check_same_probe(const LightsDocument& doc, const std::string& doc_name, const Layout& layout,
                      const ImageMeta& meta, const std::string& input) {
  const std::string lay(layout_name(layout.kind()));
  if (doc.probe.width != layout.width() || doc.probe.height != layout.height() ||
      (!doc.probe.layout.empty() && doc.probe.layout != lay))
    throw DataError(doc_name, "the lights describe a " + doc.probe.layout + " " + std::to_string(doc.probe.width) + "x" +
                                  std::to_string(doc.probe.height) + " probe, but \"" + input + "\" is " + lay + " " +
                                  std::to_string(layout.width()) + "x" + std::to_string(layout.height()) +
                                  ": the lights of another probe");
  if (!(doc.probe.nits_per_unit > 0.0)) throw DataError(doc_name, "probe.nits_per_unit must be positive");
  // Why 1e-5: the attribute is a 32-bit float (7 digits); another calibration differs far more.
  if (meta.nits_per_unit && std::fabs(*meta.nits_per_unit / doc.probe.nits_per_unit - 1.0) > 1e-5)
    throw DataError(doc_name, "the lights were measured at " + num(doc.probe.nits_per_unit, 7) + " cd/m² per unit, but \"" +
                                  input + "\" says " + num(*meta.nits_per_unit, 7) + ": the lights of another probe");
}

// The measured sky against the document's: the original probe given instead of its cut map, or
// the lights of another probe of the same size, are data errors.
void check_sky(const LightsDocument& doc, const std::string& doc_name, double sky, const std::string& input) {
  if (!doc.sky_horizontal_lux || !(*doc.sky_horizontal_lux > 0.0)) return;
  const double recorded = *doc.sky_horizontal_lux, lights = doc.lights_horizontal_lux();
  // Why 0.5 % and 2 %: the cut map written and read back differs from the extraction's
  // in-memory cut by its storage rounding (half: 2^-11 per pixel, far less on the integral);
  // the lights of another probe, or a map edited since, differ by more.
  if (lights > 0.005 * recorded && std::fabs(sky - (recorded + lights)) <= 0.005 * (recorded + lights))
    throw DataError(input, "its sky (" + num(sky, 6) + " lx) is the lights document's sky plus its lights: this is the "
                           "probe before the cut; give the cut map (probe-sun-extract -o)");
  if (std::fabs(sky / recorded - 1.0) > 0.02)
    throw DataError(doc_name, "the lights document's sky is " + num(recorded, 6) + " lx horizontal, but \"" + input +
                                  "\" gives " + num(sky, 6) + " lx: the lights of another probe, or a map edited since");
}

int run_compensate(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  CompensateOptions co;
  co.mode = parse_compensate_mode(o.mode);
  if (o.ratio) {
    if (!(*o.ratio > 0.0 && std::isfinite(*o.ratio))) throw UsageError("--ratio must be a positive number");
    co.ratio.fixed = *o.ratio;
  }
  if (o.ratio_model) co.ratio.model = parse_ratio_model(*o.ratio_model);
  co.ratio.day_of_year = o.day_of_year;
  if (o.light) co.light = *o.light - 1;
  if (o.auto_below) {
    if (co.mode == CompensateMode::kForce) throw UsageError("--auto-below is the test of --mode auto (and off), not force");
    if (!(*o.auto_below > 0.0 && *o.auto_below <= 1.0)) throw UsageError("--auto-below must be within (0, 1]");
    co.auto_below = *o.auto_below;
  }
  if (o.disk_radius_deg && !(*o.disk_radius_deg > 0.0 && *o.disk_radius_deg <= 20.0))
    throw UsageError("--disk-radius-deg must be within (0, 20]");
  if (o.input == "-" && o.lights && *o.lights == "-")
    throw UsageError("the cut map and --lights cannot both come from standard input");
  if (o.output == "-" && o.lights_out == "-")
    throw UsageError("-o - and --lights-out - cannot both use standard output");
  if (!o.output.empty() && o.output != "-" && o.input != "-" && same_file(o.input, o.output))
    throw UsageError("output is the input file; write the baked map elsewhere", o.output);
  if (o.output.empty() && o.lights_out.empty()) cli::note("neither --lights-out nor --bake -o: reporting only");
  // Both outputs are created now, so an unwritable target fails (73) before the work.
  OutputSet outputs;
  AtomicOutput* image_out = outputs.add(o.output, "-o");
  AtomicOutput* lights_out = outputs.add(o.lights_out, "--lights-out");

  std::optional<LightsDocument> given;
  if (o.lights) given = read_lights(*o.lights);  // before the map: a bad document fails fast
  auto src = open_image(o.input, c.read_options());
  std::string doc_name;
  LightsDocument doc = given ? *given : load_lights(o, src->meta(), &doc_name);
  if (given) doc_name = *o.lights;
  const ImageMeta& meta0 = src->meta();
  const std::optional<std::string> layout_hint =
      meta0.layout ? meta0.layout : doc.probe.layout.empty() ? std::nullopt : std::optional<std::string>(doc.probe.layout);
  const Layout layout = c.resolve_layout(o.input, src->width(), src->height(), layout_hint);
  check_same_probe(doc, doc_name, layout, meta0, o.input);
  std::string weights_source;
  const auto weights = probe_luminance_weights(meta0, c.colorspace, &weights_source);

  // One pass: the sky's horizontal illuminance, and the pixels when baking.
  PhotometryPass pass(layout, weights);
  Image img;
  if (o.bake) img = Image::uninitialized(src->width(), src->height());
  const std::size_t w = static_cast<std::size_t>(src->width());
  for_each_strip(*src, [&](int y0, int n, const float* r, const float* g, const float* b) {
    pass.add_rows(y0, n, r, g, b);
    if (!o.bake) return;
    const std::size_t off = static_cast<std::size_t>(y0) * w, count = static_cast<std::size_t>(n) * w;
    std::memcpy(img.plane(0) + off, r, count * sizeof(float));
    std::memcpy(img.plane(1) + off, g, count * sizeof(float));
    std::memcpy(img.plane(2) + off, b, count * sizeof(float));
  });
  cli::report_census(o.input, src->census(), src->meta());
  if (o.bake) img.meta = src->meta();
  const double k = doc.probe.nits_per_unit;
  const double sky = pass.horizontal_up() * k;
  check_sky(doc, doc_name, sky, o.input);
  double orientation = c.orientation_deg ? c.resolve_orientation(ImageMeta{}) : doc.probe.orientation_deg;
  if (c.orientation_deg && *c.orientation_deg != doc.probe.orientation_deg)
    cli::note("--orientation " + num(orientation, 6) + "° replaces the lights' " + num(doc.probe.orientation_deg, 6) + "°");
  doc.probe.orientation_deg = orientation;

  const Compensation comp = decide_compensation(doc, sky, co, doc_name);
  apply_compensation(comp, &doc);

  const json figures = comp.to_json();  // named: items() refers to it
  json details;
  details["source"] = o.input;
  for (const auto& [key, value] : figures.items()) details[key] = value;
  std::optional<BakedDisk> baked;
  std::string bake_note;
  double baked_sky = 0.0;
  const Light* subject = comp.light >= 0 ? &doc.lights[static_cast<std::size_t>(comp.light)] : nullptr;
  // A light is baked when it is the sun the compensation is about: auto's sun (compensated or
  // left alone), the forced one, or in off mode the one auto would take.
  const bool bake_subject = subject && (comp.is_sun || comp.mode == CompensateMode::kForce);
  double radius_rad = 0.0;
  if (o.bake) {
    // Why the true sun by default: the extracted light's radius includes the capture's glare and
    // the pixel grid (a clipped sun measures 1–2°); a renderer wants the 0.533° disk.
    radius_rad = o.disk_radius_deg ? *o.disk_radius_deg * kDeg
                 : o.day_of_year  ? sun_angular_diameter_rad(earth_sun_distance_au(*o.day_of_year)) / 2.0
                                  : sun_angular_diameter_rad() / 2.0;
    if (bake_subject) {
      try {
        baked = bake_light(*subject, radius_rad, layout, weights, k, &img);
      } catch (const DataError& e) {
        throw DataError(doc_name, e.what());
      }
      baked_sky = measure(img, layout, weights).horizontal_up() * k;
      details["baked"] = {{"output", o.output},
                          {"light", comp.light + 1},
                          {"radius_deg", round6(baked->radius_deg)},
                          {"solid_angle_sr", round6(baked->solid_angle_sr)},
                          {"luminance_nits", round6(baked->luminance_nits)},
                          {"pixels", baked->pixels},
                          {"map_horizontal_illuminance_lux", round6(baked_sky)}};
    } else {
      bake_note = "nothing baked (no sun: " + comp.reason + "); the output is the cut map";
      cli::warn("\"" + o.output + "\": " + bake_note);
    }
  }
  // A baked sun is in the map now: the document describes the baked map, and keeps the sun
  // marked baked (what it was), so no renderer takes it as a live light too.
  if (baked) {
    doc.lights[static_cast<std::size_t>(comp.light)].baked = true;
    doc.sky_horizontal_lux = baked_sky;
    doc.probe.file = o.output;
  }
  doc.append_history("probe-compensate", cli::command_line(), details);

  if (image_out) {
    LightsDocument inside = doc;
    inside.probe.file = o.output;
    img.meta.layout = std::string(layout_name(layout.kind()));
    img.meta.orientation_deg = orientation;
    img.meta.nits_per_unit = k;
    img.meta.lights_json = dump_lights(inside);
    const bool exr_out = o.output == "-" || extension_of(o.output) == "exr";
    bool patched = false;
    if (exr_out && o.input != "-" && img.meta.format == "openexr")
      image_out->write([&](const std::string& temp) {
        patched = write_exr_patched(temp, o.input, img, baked ? baked->rows : std::vector<int>{});
      });
    if (patched) {
      cli::note("\"" + o.output + "\": the cut map's chunks copied, only those with the disk re-encoded");
    } else {
      WriteOptions wo;
      // Why not half: the disk of a real sun is ~10⁹ cd/m², beyond half's 65504 at any usual K.
      wo.half = img.meta.pixel_type == "half" && !baked;
      wo.compression = exr_rewrite_compression(img.meta);  // a lossy input's would round the map again
      for (const auto& n : write_image(*image_out, img, wo)) cli::note("\"" + o.output + "\": " + n);
    }
  }
  if (lights_out) write_lights(*lights_out, doc);
  outputs.commit();

  const bool stdout_taken = o.output == "-" || o.lights_out == "-";
  if (c.json) {
    json j;
    j["file"] = o.input;
    j["lights"] = doc_name;
    j["lights_out"] = o.lights_out;
    j["output"] = o.output;
    j["layout"] = std::string(layout_name(layout.kind()));
    j["width"] = layout.width();
    j["height"] = layout.height();
    j["nits_per_unit"] = round6(k);
    j["nits_rule"] = doc.probe.nits_rule;
    j["luminance_weights_source"] = weights_source;
    j["orientation_deg"] = orientation;
    for (const auto& [key, value] : figures.items()) j[key] = value;
    if (subject) {
      j["azimuth_deg"] = round6(subject->azimuth_deg);
      j["compass_azimuth_deg"] = round6(std::fmod(subject->azimuth_deg + orientation + 720.0, 360.0));
    }
    if (baked) j["baked"] = details["baked"];
    (stdout_taken ? std::cerr : std::cout) << json_text(j) << "\n";
    return kExitOk;
  }
  if (stdout_taken && c.quiet) return kExitOk;
  std::ostream& os = stdout_taken ? std::cerr : std::cout;
  os << o.input << " (" << layout_name(layout.kind()) << " " << layout.width() << "x" << layout.height() << ", "
     << num(k, 6) << " cd/m² per unit: " << doc.probe.nits_rule << ") with " << doc_name << "\n";
  os << "  sky " << num(sky, 6) << " lx horizontal (the cut map's upper hemisphere)\n";
  if (subject) {
    const Light& l = *subject;
    os << "  light " << comp.light + 1 << ": " << l.kind << ", azimuth " << num(l.azimuth_deg, 5) << "° (compass "
       << num(std::fmod(l.azimuth_deg + orientation + 720.0, 360.0), 5) << "°), elevation " << num(l.elevation_deg, 5)
       << "°, " << num(comp.normal_lux_before, 6) << " lx normal, " << num(comp.horizontal_lux_before, 6)
       << " lx horizontal" << (l.saturated ? ", saturated" : "") << "\n";
    os << "  sun : sky " << num(comp.ratio_before, 4) << ", target " << num(comp.target_ratio, 4) << " ("
       << (co.ratio.fixed ? "fixed --ratio" : comp.ratio_source + " at " + num(comp.elevation_deg, 4) + "°") << ")\n";
    for (const auto& ch : comp.checks)
      os << "    " << (ch.passed ? "yes" : "no ") << "  " << ch.name << ": " << ch.detail << "\n";
  }
  os << "  " << comp.decision << ": " << comp.reason << "\n";
  if (comp.applied)
    os << "  sun ×" << num(comp.scale, 5) << ": " << num(comp.normal_lux_before, 6) << " → "
       << num(comp.normal_lux_after, 6) << " lx normal, " << num(comp.horizontal_lux_before, 6) << " → "
       << num(comp.horizontal_lux_after, 6) << " lx horizontal, sun : sky " << num(comp.ratio_before, 4) << " → "
       << num(comp.ratio_after, 4) << "\n";
  if (baked)
    os << "  baked into " << o.output << ": disk of radius " << num(baked->radius_deg, 4) << "°, "
       << num(baked->luminance_nits, 4) << " cd/m², " << baked->pixels << " px; the map now gives "
       << num(baked_sky, 6) << " lx horizontal\n";
  else if (!bake_note.empty())
    os << "  " << bake_note << "\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Correct an under-estimated sun of a cut probe against its sky: scale the sun light so that its "
               "horizontal illuminance is R times the sky's, R fixed or from a sky model at the sun's altitude.",
               "probe-compensate"};
  app.add_option("input", o.input, "The cut map from probe-sun-extract -o (- for stdin)")->required();
  app.add_option("--lights", o.lights,
                 "The lights document from probe-sun-extract --lights-out (default: the map's probe:lights)");
  app.add_option("--lights-out", o.lights_out, "The updated lights document (probe-lights/1 JSON; - for stdout)");
  auto* ra = app.add_option("--ratio", o.ratio, "Fixed target sun : sky horizontal illuminance ratio (the paper: 4)");
  app.add_option("--ratio-model", o.ratio_model,
                 "Target ratio from a sky model at the sun's altitude: " + ratio_model_names() + " (default ies-clear)")
      ->excludes(ra);
  app.add_option("--mode", o.mode, "auto (compensate an under-estimated sun), force, or off (report only)")
      ->capture_default_str();
  app.add_option("--light", o.light, "Compensate light N (1-based, as probe-sun-extract lists them) instead of the sun")
      ->check(CLI::PositiveNumber);
  app.add_option("--auto-below", o.auto_below,
                 "auto: the sun is under-estimated when its ratio is below this times the target (default 0.5)");
  app.add_option("--day-of-year", o.day_of_year,
                 "Day of year (1-366): E_xt of the IES models and the baked sun's size from the Earth-Sun distance")
      ->check(CLI::Range(1, 366));
  auto* bk = app.add_flag("--bake", o.bake, "Put the sun back into the map as a disk (with -o)");
  auto* out = app.add_option("-o,--output", o.output, "The baked map (.exr, .hdr, .pfm, .tif; - for stdout), with --bake");
  bk->needs(out);
  out->needs(bk);
  app.add_option("--disk-radius-deg", o.disk_radius_deg,
                 "Angular radius of the baked disk (default: the sun's, 0.2665 at mean distance)")
      ->needs(bk);
  cli::add_probe_input_options(app, o.common, /*photometry=*/false);
  return cli::run(app, argc, argv, [&] { return run_compensate(o); });
}
