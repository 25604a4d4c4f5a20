// probe-reconstruct's pipeline (probe/pipeline/reconstruct.h).
#include "probe/pipeline/reconstruct.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "probe/core/number_format.h"
#include "probe/io/map_write.h"
#include "probe/photometry/photometry.h"

#include <cmath>
#include <ostream>

namespace probe {
namespace {

// The --ReportJson report (and the lights document's history entry), keys in their documented order.
ReportJson report_of(const ReconstructJob& o, const ReconstructResult& x) {
  const bool fit = o.sky == "fit", fit_type = o.sky == "fit-type";
  ReportJson rep;
  rep["file"] = o.input;
  rep["place"] = {{"label", place_label(x.cap.place)}, {"latitude_deg", x.cap.site.latitude_deg},
                  {"longitude_deg", x.cap.site.longitude_deg}, {"from", x.cap.place_how}};
  rep["time"] = {{"utc", format_iso8601(x.cap.time.utc)}, {"from", x.cap.time_how}};
  rep["orientation_deg"] = round_sig6(x.cap.orientation_deg);
  rep["orientation_from"] = x.cap.orientation_how;
  rep["derived"] = x.cap.derived;
  ReportJson sun = {{"elevation_deg", round_sig6(x.cap.sun_elevation_deg)}, {"compass_azimuth_deg", round_sig6(x.cap.sun.azimuth_deg)},
              {"map_azimuth_deg", round_sig6(x.sun_map_azimuth_deg)}};
  if (x.seen)
    sun.update({{"extracted_elevation_deg", round_sig6(x.seen->elevation_deg)},
                {"extracted_map_azimuth_deg", round_sig6(x.seen->azimuth_deg)},
                {"direction_difference_deg", round_sig6(*x.sun.difference_deg)}});
  sun["placement"] = !x.seen ? "solar-position" : x.sun.extracted_is_sun ? "extracted-moved" : "extracted-not-the-sun";
  sun["placed"] = x.sun.placed;
  sun["day_of_year"] = x.day_of_year;
  rep["sun"] = sun;
  ReportJson sky;
  sky["model"] = fit ? std::string("fit") : fit_type ? std::string("fit-type") : o.sky;
  sky["spec"] = x.sky.spec.name();
  sky["daylight"] = x.sky.condition == IesSky::kClear ? "clear" : "partly-cloudy";
  if (x.fitted) {
    sky["fit"] = {{"a", round_sig6(x.fitted->coefficients.a)}, {"b", round_sig6(x.fitted->coefficients.b)},
                  {"c", round_sig6(x.fitted->coefficients.c)}, {"d", round_sig6(x.fitted->coefficients.d)},
                  {"e", round_sig6(x.fitted->coefficients.e)}, {"zenith_nits", round_sig6(x.fitted->zenith_nits)},
                  {"samples", x.fitted->samples}, {"loss", o.loss}, {"loss_scale", o.loss_scale},
                  {"cost", round_sig6(x.fitted->cost)}, {"rms_inlier", round_sig6(x.fitted->rms_inlier)},
                  {"median_abs_residual", round_sig6(x.fitted->median_abs_residual)},
                  {"outlier_fraction", round_sig6(x.fitted->outlier_fraction)},
                  {"nearest_type", x.fitted->nearest_type}, {"nearest_type_rms", round_sig6(x.fitted->nearest_type_rms)}};
    if (fit_type) sky["fit"]["standard_type"] = x.fitted->standard_type;
  }
  double cal_az = 0, cal_el = 0;
  if (x.sky.calibration_point) azimuth_elevation_deg(x.sky.calibration.direction, &cal_az, &cal_el);
  ReportJson cj = {{"from", x.sky.calibration_how}, {"map_zenith_nits", round_sig6(x.sky.calibration.zenith_nits)}, {"samples_used", x.sky.calibration.samples_used}};
  if (x.sky.calibration_point)
    cj.update({{"azimuth_deg", round_sig6(cal_az)}, {"elevation_deg", round_sig6(cal_el)}, {"pixel", {x.sky.calibration.x, x.sky.calibration.y}},
               {"map_nits", round_sig6(x.sky.calibration.map_nits)}, {"model_relative", round_sig6(x.sky.calibration.model_relative)}});
  sky["calibration"] = cj;
  sky["model_zenith_nits"] = round_sig6(x.sky.model_zenith_nits);
  sky["zenith_nits"] = round_sig6(x.sky.sky_zenith_nits);
  sky["scale_to"] = o.scale_to;
  sky["nits_per_unit_in"] = round_sig6(x.sky.nits_per_unit_in);
  sky["nits_rule_in"] = x.probe.nits.rule;
  sky["nits_per_unit"] = round_sig6(x.sky.nits_per_unit);
  sky["sky_scale"] = round_sig6(x.sky.nits_per_unit / x.sky.nits_per_unit_in);
  sky["replace_sky"] = o.replace_sky;
  sky["replaced_pixels"] = x.sky.replaced_pixels;
  sky["horizontal_illuminance_lux"] = round_sig6(x.sky.sky_horizontal_lux);
  rep["sky"] = sky;
  rep["sun_illuminance_lux"] = {{"map", round_sig6(x.sun_map_lux)}, {"model_direct_normal", round_sig6(x.sky.model_direct_normal_lux)},
                                {"reconstructed", round_sig6(x.sky.sun_illuminance_lux)},
                                {"reconstructed_horizontal", round_sig6(x.sky.sun_illuminance_lux * std::sin(x.cap.sun_elevation_deg * kDeg))}};
  return rep;
}

}  // namespace

ReconstructResult run_reconstruct(const ReconstructJob& o, const Diagnostics& diag) {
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
  if (o.output.empty() && o.lights_out.empty()) diag.note("neither -o nor --lights-out: reporting only");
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
  ReconstructResult x{open_probe(o.input, o.probe), {}, {}, {}, {}, {}, {}, 0, 0, 0, {}};
  Probe& p = x.probe;
  const double horizontal_units = read_probe_measured(&p).horizontal_up();
  Image& img = p.image;
  const Layout& layout = *p.layout;
  const auto& weights = p.weights;
  settle_nits(&p, o.probe, horizontal_units, diag);
  const double k = p.nits_per_unit();
  if (!p.lights) throw UsageError("no lights: give --lights LIGHTS.json (from probe-sun-extract)", o.input);
  LightsDocument& doc = x.doc = *p.lights;
  // The extracted sun, if any above the horizon: it derives what is not given, and is moved to
  // the solar position; without one the sun is placed by the solar position alone.
  int sun_index = find_sun(doc);
  std::optional<Vec3> sun_seen;
  if (sun_index >= 0 && doc.lights[sun_index].elevation_deg > 0.0) {
    sun_seen = doc.lights[sun_index].direction.normalized();
    x.seen = SeenSun{};
    azimuth_elevation_deg(*sun_seen, &x.seen->azimuth_deg, &x.seen->elevation_deg);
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
  co.orientation_deg = o.probe.orientation_deg;
  x.cap = resolve_capture(co, img.meta, x.seen, o.input);
  const CaptureContext& cap = x.cap;
  for (const auto& w : cap.warnings) diag.warn(w);
  x.sun = reconstruct_sun(cap, sun_seen, o.input);
  const ReconstructedSun& sun = x.sun;
  if (!sun.warning.empty()) diag.warn(sun.warning);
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
    placed.solid_angle_sr = 2.0 * kPi * (1.0 - std::cos(radius_rad));
    placed.extra["kind_reason"] = sun.placed;
    doc.lights.push_back(placed);
    sun_index = static_cast<int>(doc.lights.size()) - 1;
  }
  x.day_of_year = day_of_year(cap.time.utc);

  // The sky model and its calibration.
  std::vector<unsigned char> mask;
  if (o.mask) {
    mask = sky_mask(read_image(*o.mask, ReadOptions{}), img, *o.mask);
    ro.mask = &mask;
  }
  const auto samples = probe_sky_samples(img, layout, weights, k, sun.direction, ro);
  x.fitted = fit_probe_sky(samples, sun.direction, ro, o.input);
  if (x.fitted) diag.note(x.fitted->report);  // Ceres' BriefReport, under -v
  x.sky = reconstruct_sky(&img, layout, weights, k, sun.direction, cap.sun_elevation_deg, x.day_of_year, samples,
                          x.fitted, ro, o.input);
  const SkyReconstruction& r = x.sky;

  // The lights.
  const bool fit = o.sky == "fit", fit_type = o.sky == "fit-type";
  x.sun_map_lux = rescale_lights(&doc, sun_index, weights, sun.direction, r);
  x.sun_map_azimuth_deg = doc.lights[sun_index].azimuth_deg;
  doc.probe.file = o.output.empty() || o.output == "-" ? o.input : o.output;
  doc.probe.layout = std::string(layout_name(layout.kind()));
  doc.probe.width = layout.width();
  doc.probe.height = layout.height();
  doc.probe.nits_rule = "probe-reconstruct " + std::string(fit ? "fit" : fit_type ? "fit-type" : o.sky);
  doc.probe.orientation_deg = cap.orientation_deg;

  x.report = report_of(o, x);
  ReportJson details = x.report;
  details.erase("file");
  doc.append_history("probe-reconstruct", o.command_line, details);

  if (image_out) {
    img.meta.layout = std::string(layout_name(layout.kind()));
    img.meta.orientation_deg = cap.orientation_deg;
    img.meta.nits_per_unit = r.nits_per_unit;
    img.meta.lights_json = dump_lights(doc);
    // Only the replaced rows need re-encoding; the rest, and every attribute (the capture
    // metadata too), is copied as it was.
    write_map(*image_out, o.output, o.input, img, r.replaced_rows, MapWriteOptions{}, "replaced sky", diag);
  }
  if (lights_out) write_lights(*lights_out, doc);
  outputs.commit();
  return x;
}

ReportJson reconstruct_json(const ReconstructJob& job, const ReconstructResult& r) {
  ReportJson j = r.report;
  j["output"] = job.output;
  j["lights_out"] = job.lights_out;
  return j;
}

// The text report.
void print_reconstruct(std::ostream& os, const ReconstructJob& o, const ReconstructResult& x) {
  const Layout& layout = *x.probe.layout;
  double cal_az = 0, cal_el = 0;
  if (x.sky.calibration_point) azimuth_elevation_deg(x.sky.calibration.direction, &cal_az, &cal_el);
  os << o.input << " (" << layout_name(layout.kind()) << " " << layout.width() << "x" << layout.height() << ", " << format_sig(x.sky.nits_per_unit_in, 6)
     << " cd/m² per unit: " << x.probe.nits.rule << ")\n";
  os << "  place: " << place_label(x.cap.place) << " (" << format_fixed(x.cap.site.latitude_deg, 4) << ", "
     << format_fixed(x.cap.site.longitude_deg, 4) << ") from " << x.cap.place_how << "\n";
  os << "  time: " << format_iso8601(x.cap.time.utc) << " from " << x.cap.time_how << "\n";
  os << "  orientation: " << format_fixed(x.cap.orientation_deg, 3) << "° from " << x.cap.orientation_how << "\n";
  os << "  sun: elevation " << format_fixed(x.cap.sun_elevation_deg, 3) << "°, compass azimuth " << format_fixed(x.cap.sun.azimuth_deg, 3)
     << "° (map " << format_fixed(x.sun_map_azimuth_deg, 3) << "°); ";
  if (!x.seen) os << "no sun was extracted: placed by the solar position\n";
  else if (x.sun.extracted_is_sun) os << format_fixed(*x.sun.difference_deg, 3) << "° from the extracted sun\n";
  else os << format_fixed(*x.sun.difference_deg, 3) << "° from the extracted light, which is not the sun\n";
  os << "  sky: " << x.sky.spec.name() << ", RP-21 " << (x.sky.condition == IesSky::kClear ? "clear" : "partly cloudy")
     << " daylight, calibrated by " << x.sky.calibration_how;
  if (x.sky.calibration_point)
    os << " at azimuth " << format_fixed(cal_az, 2) << "°, elevation " << format_fixed(cal_el, 2) << "° (pixel " << x.sky.calibration.x << ","
       << x.sky.calibration.y << ")";
  os << ": zenith " << format_sig(x.sky.calibration.zenith_nits, 6) << " cd/m² in the map, " << format_sig(x.sky.model_zenith_nits, 6) << " in the model\n";
  if (x.fitted)
    os << "  fit: a " << format_sig(x.fitted->coefficients.a, 4) << ", b " << format_sig(x.fitted->coefficients.b, 4) << ", c "
       << format_sig(x.fitted->coefficients.c, 4) << ", d " << format_sig(x.fitted->coefficients.d, 4) << ", e "
       << format_sig(x.fitted->coefficients.e, 4) << " over " << x.fitted->samples << " samples: inlier RMS "
       << format_sig(100 * x.fitted->rms_inlier, 3) << " %, " << format_sig(100 * x.fitted->outlier_fraction, 3)
       << " % outliers; nearest standard type " << x.fitted->nearest_type << "\n";
  os << "  scale to the " << o.scale_to << ": " << format_sig(x.sky.nits_per_unit, 6) << " cd/m² per unit (sky × " << format_sig(x.sky.nits_per_unit / x.sky.nits_per_unit_in, 6)
     << "), sky " << format_sig(x.sky.sky_horizontal_lux, 6) << " lx horizontal";
  if (o.replace_sky != "none") os << ", " << x.sky.replaced_pixels << " pixels replaced by the model";
  os << "\n  sun illuminance: " << format_sig(x.sun_map_lux, 7) << " lx from the map -> " << format_sig(x.sky.sun_illuminance_lux, 7)
     << " lx reconstructed (normal incidence; " << format_sig(x.sky.sun_illuminance_lux * std::sin(x.cap.sun_elevation_deg * kDeg), 7) << " lx horizontal)\n";
}


}  // namespace probe
