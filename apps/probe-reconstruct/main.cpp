// probe-reconstruct: rebuild a cut probe's sun and sky from a standard or fitted sky model,
// calibrated through a sky point (the seed's §4 second method; man/probe-reconstruct.pod).
// Place, date, time, zone and orientation are taken from the options or the file; the time of
// day and the orientation can be derived from the extracted sun.
#include "tool.h"

#include "probe/capture/capture_context.h"
#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/core/json_text.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/reconstruct/reconstruction.h"
#include "probe/version.h"

#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include <cmath>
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
  std::string output;
  std::string lights_out;
  std::optional<std::string> lights;
  std::optional<std::string> place, lat, lon, date, time, tz;
  std::optional<double> elevation_m;
  bool morning = false, afternoon = false;
  std::string sky = "cie:12";
  std::optional<std::string> daylight;
  std::string sky_point = "auto";
  std::optional<std::string> sky_pixel;
  std::string scale_to = "model";
  std::string loss = "cauchy";
  double loss_scale = 0.02;
  std::optional<std::string> mask;
  std::string replace_sky = "none";
  double occluder_ratio = 0.8;
  int samples = 4000;
};

// What the report shows, from the steps of the reconstruction.
struct Outcome {
  const CaptureContext& cap;
  const ReconstructedSun& sun;
  const SkyReconstruction& r;
  const std::optional<SkyFitResult>& fitted;
  const NitsChoice& nits;
  std::optional<SeenSun> seen;                // the extracted sun's, if any
  double sun_map_azimuth_deg;                 // the reconstructed sun's
  double sun_map_lux;                         // the map's sun at the probe's nits per unit
  int day_of_year;
  const SkyPointCalibration& cal = r.calibration;
  double k = r.nits_per_unit_in, k_out = r.nits_per_unit;  // cd/m² per unit, in and out
  double e_sun = r.sun_illuminance_lux;                      // reconstructed, normal incidence (lx)
  double alpha = cap.sun_elevation_deg * kDeg;              // solar altitude (rad)
};

// The --json report (and the lights document's history entry), keys in their documented order.
json report_json(const Options& o, const Outcome& x) {
  const bool fit = o.sky == "fit", fit_type = o.sky == "fit-type";
  json rep;
  rep["file"] = o.input;
  rep["place"] = {{"label", place_label(x.cap.place)}, {"latitude_deg", x.cap.site.latitude_deg},
                  {"longitude_deg", x.cap.site.longitude_deg}, {"from", x.cap.place_how}};
  rep["time"] = {{"utc", format_iso8601(x.cap.time.utc)}, {"from", x.cap.time_how}};
  rep["orientation_deg"] = round6(x.cap.orientation_deg);
  rep["orientation_from"] = x.cap.orientation_how;
  rep["derived"] = x.cap.derived;
  json sun = {{"elevation_deg", round6(x.cap.sun_elevation_deg)}, {"compass_azimuth_deg", round6(x.cap.sun.azimuth_deg)},
              {"map_azimuth_deg", round6(x.sun_map_azimuth_deg)}};
  if (x.seen)
    sun.update({{"extracted_elevation_deg", round6(x.seen->elevation_deg)},
                {"extracted_map_azimuth_deg", round6(x.seen->azimuth_deg)},
                {"direction_difference_deg", round6(*x.sun.difference_deg)}});
  sun["placement"] = !x.seen ? "solar-position" : x.sun.extracted_is_sun ? "extracted-moved" : "extracted-not-the-sun";
  sun["placed"] = x.sun.placed;
  sun["day_of_year"] = x.day_of_year;
  rep["sun"] = sun;
  json sky;
  sky["model"] = fit ? std::string("fit") : fit_type ? std::string("fit-type") : o.sky;
  sky["spec"] = x.r.spec.name();
  sky["daylight"] = x.r.condition == IesSky::kClear ? "clear" : "partly-cloudy";
  if (x.fitted) {
    sky["fit"] = {{"a", round6(x.fitted->coefficients.a)}, {"b", round6(x.fitted->coefficients.b)},
                  {"c", round6(x.fitted->coefficients.c)}, {"d", round6(x.fitted->coefficients.d)},
                  {"e", round6(x.fitted->coefficients.e)}, {"zenith_nits", round6(x.fitted->zenith_nits)},
                  {"samples", x.fitted->samples}, {"loss", o.loss}, {"loss_scale", o.loss_scale},
                  {"cost", round6(x.fitted->cost)}, {"rms_inlier", round6(x.fitted->rms_inlier)},
                  {"median_abs_residual", round6(x.fitted->median_abs_residual)},
                  {"outlier_fraction", round6(x.fitted->outlier_fraction)},
                  {"nearest_type", x.fitted->nearest_type}, {"nearest_type_rms", round6(x.fitted->nearest_type_rms)}};
    if (fit_type) sky["fit"]["standard_type"] = x.fitted->standard_type;
  }
  double cal_az = 0, cal_el = 0;
  if (x.r.calibration_point) azimuth_elevation_deg(x.cal.direction, &cal_az, &cal_el);
  json cj = {{"from", x.r.calibration_how}, {"map_zenith_nits", round6(x.cal.zenith_nits)}, {"samples_used", x.cal.samples_used}};
  if (x.r.calibration_point)
    cj.update({{"azimuth_deg", round6(cal_az)}, {"elevation_deg", round6(cal_el)}, {"pixel", {x.cal.x, x.cal.y}},
               {"map_nits", round6(x.cal.map_nits)}, {"model_relative", round6(x.cal.model_relative)}});
  sky["calibration"] = cj;
  sky["model_zenith_nits"] = round6(x.r.model_zenith_nits);
  sky["zenith_nits"] = round6(x.r.sky_zenith_nits);
  sky["scale_to"] = o.scale_to;
  sky["nits_per_unit_in"] = round6(x.k);
  sky["nits_rule_in"] = x.nits.rule;
  sky["nits_per_unit"] = round6(x.k_out);
  sky["sky_scale"] = round6(x.k_out / x.k);
  sky["replace_sky"] = o.replace_sky;
  sky["replaced_pixels"] = x.r.replaced_pixels;
  sky["horizontal_illuminance_lux"] = round6(x.r.sky_horizontal_lux);
  rep["sky"] = sky;
  rep["sun_illuminance_lux"] = {{"map", round6(x.sun_map_lux)}, {"model_direct_normal", round6(x.r.model_direct_normal_lux)},
                                {"reconstructed", round6(x.e_sun)},
                                {"reconstructed_horizontal", round6(x.e_sun * std::sin(x.alpha))}};
  return rep;
}

// The text report.
void print_report(std::ostream& os, const Options& o, const Outcome& x, const Layout& layout) {
  double cal_az = 0, cal_el = 0;
  if (x.r.calibration_point) azimuth_elevation_deg(x.cal.direction, &cal_az, &cal_el);
  os << o.input << " (" << layout_name(layout.kind()) << " " << layout.width() << "x" << layout.height() << ", " << num(x.k, 6)
     << " cd/m² per unit: " << x.nits.rule << ")\n";
  os << "  place: " << place_label(x.cap.place) << " (" << cli::fixed(x.cap.site.latitude_deg, 4) << ", "
     << cli::fixed(x.cap.site.longitude_deg, 4) << ") from " << x.cap.place_how << "\n";
  os << "  time: " << format_iso8601(x.cap.time.utc) << " from " << x.cap.time_how << "\n";
  os << "  orientation: " << cli::fixed(x.cap.orientation_deg, 3) << "° from " << x.cap.orientation_how << "\n";
  os << "  sun: elevation " << cli::fixed(x.cap.sun_elevation_deg, 3) << "°, compass azimuth " << cli::fixed(x.cap.sun.azimuth_deg, 3)
     << "° (map " << cli::fixed(x.sun_map_azimuth_deg, 3) << "°); ";
  if (!x.seen) os << "no sun was extracted: placed by the solar position\n";
  else if (x.sun.extracted_is_sun) os << cli::fixed(*x.sun.difference_deg, 3) << "° from the extracted sun\n";
  else os << cli::fixed(*x.sun.difference_deg, 3) << "° from the extracted light, which is not the sun\n";
  os << "  sky: " << x.r.spec.name() << ", RP-21 " << (x.r.condition == IesSky::kClear ? "clear" : "partly cloudy")
     << " daylight, calibrated by " << x.r.calibration_how;
  if (x.r.calibration_point)
    os << " at azimuth " << cli::fixed(cal_az, 2) << "°, elevation " << cli::fixed(cal_el, 2) << "° (pixel " << x.cal.x << ","
       << x.cal.y << ")";
  os << ": zenith " << num(x.cal.zenith_nits, 6) << " cd/m² in the map, " << num(x.r.model_zenith_nits, 6) << " in the model\n";
  if (x.fitted)
    os << "  fit: a " << num(x.fitted->coefficients.a, 4) << ", b " << num(x.fitted->coefficients.b, 4) << ", c "
       << num(x.fitted->coefficients.c, 4) << ", d " << num(x.fitted->coefficients.d, 4) << ", e "
       << num(x.fitted->coefficients.e, 4) << " over " << x.fitted->samples << " samples: inlier RMS "
       << num(100 * x.fitted->rms_inlier, 3) << " %, " << num(100 * x.fitted->outlier_fraction, 3)
       << " % outliers; nearest standard type " << x.fitted->nearest_type << "\n";
  os << "  scale to the " << o.scale_to << ": " << num(x.k_out, 6) << " cd/m² per unit (sky × " << num(x.k_out / x.k, 6)
     << "), sky " << num(x.r.sky_horizontal_lux, 6) << " lx horizontal";
  if (o.replace_sky != "none") os << ", " << x.r.replaced_pixels << " pixels replaced by the model";
  os << "\n  sun illuminance: " << num(x.sun_map_lux, 7) << " lx from the map -> " << num(x.e_sun, 7)
     << " lx reconstructed (normal incidence; " << num(x.e_sun * std::sin(x.alpha), 7) << " lx horizontal)\n";
}

int run_reconstruct(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  ReconstructOptions ro;
  ro.sky = o.sky;
  ro.replace = parse_replace_sky(o.replace_sky);
  ro.fit.loss = parse_robust_loss(o.loss);
  ro.fit.loss_scale = o.loss_scale;
  if (!(o.loss_scale > 0.0 && std::isfinite(o.loss_scale))) throw UsageError("--loss-scale must be positive");
  if (!(o.occluder_ratio > 0.0 && o.occluder_ratio < 1.0)) throw UsageError("--occluder-ratio must be within (0, 1)");
  if (o.scale_to != "model" && o.scale_to != "map") throw UsageError("--scale-to must be model or map");
  if (o.output == "-" && o.lights_out == "-") throw UsageError("-o - and --lights-out - cannot both use standard output");
  if (!o.output.empty() && o.output != "-" && same_file(o.input, o.output))
    throw UsageError("output is the input file; write the reconstructed probe elsewhere", o.output);
  if (o.output.empty() && o.lights_out.empty()) cli::note("neither -o nor --lights-out: reporting only");
  named_sky(ro);  // an unknown --sky is reported before any file is read
  ro.occluder_ratio = o.occluder_ratio;
  ro.scale_to_model = o.scale_to == "model";
  ro.samples = o.samples;
  ro.sky_point = o.sky_point;
  ro.sky_pixel = o.sky_pixel;
  if (o.daylight) ro.daylight = *o.daylight == "clear" ? IesSky::kClear : IesSky::kPartlyCloudy;
  OutputSet outputs;
  AtomicOutput* image_out = outputs.add(o.output, "-o");
  AtomicOutput* lights_out = outputs.add(o.lights_out, "--lights-out");

  // Inputs: the cut probe and its lights.
  Image img = read_image(o.input, c.read_options());
  const Layout layout = c.resolve_layout(o.input, img.width(), img.height(), img.meta.layout);
  std::string weights_source;
  const auto weights = probe_luminance_weights(img.meta, c.colorspace, &weights_source);
  NitsChoice nits;
  try {
    nits = choose_nits(img.meta, c.nits_per_unit, c.calibrate_lux, measure(img, layout, weights).horizontal_up());
  } catch (const DataError& err) {
    throw DataError(o.input, err.what());
  }
  const double k = nits.nits_per_unit;
  LightsDocument doc;
  std::string lights_path = o.lights.value_or(o.input);
  if (o.lights) doc = read_lights(*o.lights);
  else if (!img.meta.lights_json.empty()) doc = parse_lights(img.meta.lights_json, o.input);
  else throw UsageError("no lights: give --lights LIGHTS.json (from probe-sun-extract)", o.input);
  // The extracted sun, if any above the horizon: it derives what is not given, and is moved to
  // the solar position; without one the sun is placed by the solar position alone.
  int sun_index = find_sun(doc);
  std::optional<Vec3> sun_seen;
  std::optional<SeenSun> seen;
  if (sun_index >= 0 && doc.lights[sun_index].elevation_deg > 0.0) {
    sun_seen = doc.lights[sun_index].direction.normalized();
    seen = SeenSun{};
    azimuth_elevation_deg(*sun_seen, &seen->azimuth_deg, &seen->elevation_deg);
  }

  // Where, when and which way; the sun there and then.
  CaptureOptions co;
  co.where = {o.place, o.lat, o.lon};
  co.elevation_m = o.elevation_m;
  co.date = o.date;
  co.time = o.time;
  co.tz = o.tz;
  if (o.morning) co.morning = true;
  if (o.afternoon) co.morning = false;
  co.orientation_deg = c.orientation_deg;
  const CaptureContext cap = resolve_capture(co, img.meta, seen, o.input);
  for (const auto& w : cap.warnings) cli::warn(w);
  const ReconstructedSun sun = reconstruct_sun(cap, sun_seen, o.input);
  if (!sun.warning.empty()) cli::warn(sun.warning);
  if (!sun.extracted_is_sun) {
    if (sun_index >= 0) {
      doc.lights[sun_index].kind = "bright-source";
      doc.lights[sun_index].extra["kind_reason"] = "not the sun: " + sun.placed;
    }
    Light placed;
    placed.kind = "sun";
    placed.direction = sun.direction;
    // The sun's disc at the capture's Earth–Sun distance, for renderers that draw lights as disks.
    const double radius_rad = sun_angular_diameter_rad(cap.sun.earth_sun_distance_au) / 2.0;
    placed.angular_radius_deg = radius_rad / kDeg;
    placed.solid_angle_sr = 2.0 * 3.14159265358979323846 * (1.0 - std::cos(radius_rad));
    placed.extra["kind_reason"] = sun.placed;
    doc.lights.push_back(placed);
    sun_index = static_cast<int>(doc.lights.size()) - 1;
  }
  const double sun_elev = cap.sun_elevation_deg;
  const int doy = day_of_year(cap.time.utc);

  // The sky model and its calibration.
  std::vector<unsigned char> mask;
  if (o.mask) {
    mask = sky_mask(read_image(*o.mask, ReadOptions{}), img, *o.mask);
    ro.mask = &mask;
  }
  const auto samples = probe_sky_samples(img, layout, weights, k, sun.direction, ro);
  const auto fitted = fit_probe_sky(samples, sun.direction, ro, o.input);
  if (fitted) cli::note(fitted->report);  // Ceres' BriefReport, under -v (build-notes §2.4)
  const SkyReconstruction r =
      reconstruct_sky(&img, layout, weights, k, sun.direction, sun_elev, doy, samples, fitted, ro, o.input);
  const double k_out = r.nits_per_unit;

  // The lights.
  const bool fit = o.sky == "fit", fit_type = o.sky == "fit-type";
  const double sun_map_e = rescale_lights(&doc, sun_index, weights, sun.direction, r);
  const Light& s = doc.lights[sun_index];
  doc.probe.file = o.output.empty() || o.output == "-" ? o.input : o.output;
  doc.probe.layout = std::string(layout_name(layout.kind()));
  doc.probe.width = layout.width();
  doc.probe.height = layout.height();
  doc.probe.nits_rule = "probe-reconstruct " + std::string(fit ? "fit" : fit_type ? "fit-type" : o.sky);
  doc.probe.orientation_deg = cap.orientation_deg;

  const Outcome x{cap, sun, r, fitted, nits, seen, s.azimuth_deg, sun_map_e, doy};
  json rep = report_json(o, x);
  json details = rep;
  details.erase("file");
  doc.append_history("probe-reconstruct", cli::command_line(), details);

  if (image_out) {
    img.meta.layout = std::string(layout_name(layout.kind()));
    img.meta.orientation_deg = cap.orientation_deg;
    img.meta.nits_per_unit = k_out;
    img.meta.lights_json = dump_lights(doc);
    const bool exr_out = o.output == "-" || extension_of(o.output) == "exr";
    bool patched = false;
    // Why patch: only the replaced rows need re-encoding; the rest, and every attribute (the
    // capture metadata too), is copied as it was.
    if (exr_out && o.input != "-" && img.meta.format == "openexr")
      image_out->write([&](const std::string& temp) { patched = write_exr_patched(temp, o.input, img, r.replaced_rows); });
    if (!patched) {
      WriteOptions wo;
      wo.half = img.meta.pixel_type == "half";
      wo.compression = exr_rewrite_compression(img.meta);  // a lossy input's would round the map again
      for (const auto& n : write_image(*image_out, img, wo)) cli::note("\"" + o.output + "\": " + n);
    }
  }
  if (lights_out) write_lights(*lights_out, doc);
  outputs.commit();

  const bool stdout_taken = o.output == "-" || o.lights_out == "-";
  std::ostream& os = stdout_taken ? std::cerr : std::cout;
  if (c.json) {
    rep["output"] = o.output;
    rep["lights_out"] = o.lights_out;
    os << json_text(rep) << "\n";
    return kExitOk;
  }
  if (stdout_taken && c.quiet) return kExitOk;
  print_report(os, o, x, layout);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres logs through glog (build-notes §2.4): to stderr only, errors only, no log files.
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 2;
  google::InitGoogleLogging(argv[0]);
  Options o;
  CLI::App app{"Rebuild a cut probe's sun and sky from a standard or fitted sky model, calibrated through a sky point.",
               "probe-reconstruct"};
  app.add_option("input", o.input, "Cut probe (from probe-sun-extract)")->required();
  app.add_option("--lights", o.lights, "Lights document of the cut (default: the probe's probe:lights attribute)");
  app.add_option("-o,--output", o.output, "Output probe: the same pixels (sky replaced as asked), new nits per unit");
  app.add_option("--lights-out", o.lights_out, "Output lights document with the reconstructed sun");
  auto* pl = app.add_option("--place", o.place, "Where: a gazetteer place name or coordinates in any notation");
  auto* la = app.add_option("--lat", o.lat, "Latitude (degrees north, decimal or DMS), with --lon");
  auto* lo = app.add_option("--lon", o.lon, "Longitude (degrees east, decimal or DMS), with --lat");
  la->needs(lo);
  lo->needs(la);
  pl->excludes(la)->excludes(lo);
  app.add_option("--elevation-m", o.elevation_m, "Observer's elevation above sea level (m; default: the file's altitude attribute, else 0)");
  app.add_option("--date", o.date, "Local date YYYY-MM-DD (the time of day follows from the sun)");
  app.add_option("--time", o.time, "HH:MM[:SS] local time on --date, or ISO 8601 (Z, offset or local)");
  app.add_option("--tz", o.tz, "IANA time zone (default: the place's)");
  auto* mo = app.add_flag("--morning", o.morning, "When the time is derived: the morning crossing");
  auto* af = app.add_flag("--afternoon", o.afternoon, "When the time is derived: the afternoon crossing");
  mo->excludes(af);
  app.add_option("--sky", o.sky,
                 "Sky model: cie:1…cie:15, ies-clear, ies-partly-cloudy, fit, fit-type, or any of " + sky_spec_names())
      ->capture_default_str();
  app.add_option("--daylight", o.daylight, "RP-21 daylight for the sun and the model's sky: clear or partly-cloudy "
                                           "(default from the model)")
      ->check(CLI::IsMember({"clear", "partly-cloudy"}));
  auto* sp = app.add_option("--sky-point", o.sky_point, "Calibration point AZ,EL (map degrees) or auto")
                 ->capture_default_str();
  app.add_option("--sky-pixel", o.sky_pixel, "Calibration point as pixel X,Y")->excludes(sp);
  app.add_option("--scale-to", o.scale_to, "model: the model's absolute daylight sets the scale (the map is "
                                           "recalibrated); map: the map's nits are trusted")
      ->capture_default_str();
  app.add_option("--loss", o.loss, "Robust loss of the fits: cauchy or huber")->capture_default_str();
  app.add_option("--loss-scale", o.loss_scale, "Loss scale, in ln luminance (0.02: about 2 %)")->capture_default_str();
  app.add_option("--mask", o.mask, "Image of the probe's size: pixels > 0.5 in its first channel are not sky");
  app.add_option("--replace-sky", o.replace_sky, "none, masked (occluders and --mask) or all: sky pixels from the model")
      ->capture_default_str();
  app.add_option("--occluder-ratio", o.occluder_ratio, "masked: pixels below this fraction of the model are occluders")
      ->capture_default_str();
  app.add_option("--samples", o.samples, "Sky sample directions for calibration and fits")
      ->check(CLI::Range(100, 1000000))
      ->capture_default_str();
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  return cli::run(app, argc, argv, [&] { return run_reconstruct(o); });
}
