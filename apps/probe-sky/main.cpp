// probe-sky: synthetic probes from standard sky models with a sun disk of exact energy, a
// Lambertian ground and optional capture defects, with their ground truth (man/probe-sky.pod).
#include "tool.h"

#include "probe/colorspace.h"
#include "probe/daylight.h"
#include "probe/error.h"
#include "probe/lights.h"
#include "probe/sky_render.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>

namespace {

using namespace probe;
using json = nlohmann::ordered_json;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Options {
  cli::CommonOptions common;
  std::string output;
  std::optional<std::string> truth;
  std::string model = "cie:12";
  double sun_elevation_deg = 0.0;
  double sun_azimuth_deg = 180.0;
  std::optional<double> zenith_luminance, sky_illuminance;
  std::string ies_sky = "clear";
  std::optional<double> sun_illuminance;
  bool no_sun = false;
  std::optional<double> sun_diameter_deg;
  std::optional<int> day_of_year;
  double ground_albedo = 0.2;
  std::string layout = "latlong";
  int width = 2048;
  double nits_per_unit = 179.0;
  bool float_out = false;
  std::string compression = "zip";
  CaptureDefects defects;
};

IesSky ies_condition(const std::string& s) {
  return s == "clear" ? IesSky::kClear : s == "partly-cloudy" ? IesSky::kPartlyCloudy : IesSky::kOvercast;
}

int run_sky(const Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  for (double v : {o.sun_elevation_deg, o.sun_azimuth_deg, o.defects.exposure_ev})
    if (!std::isfinite(v)) throw UsageError("angles and exposures must be finite numbers");
  if (o.sun_elevation_deg < 0.0 || o.sun_elevation_deg > 90.0)
    throw UsageError("--sun-elevation must be within 0…90 degrees");
  if (!(o.defects.sun_scale > 0.0)) throw UsageError("--sun-scale must be positive");
  AtomicOutput out(o.output);  // fail early (73)
  const double orientation = c.resolve_orientation(ImageMeta{});
  const double alpha = o.sun_elevation_deg * kDeg;
  const double map_azimuth = o.sun_azimuth_deg - orientation;  // compass = map + orientation
  const Vec3 sun = direction_from_deg(map_azimuth, o.sun_elevation_deg);

  SkyRenderSpec spec;
  spec.sky = parse_sky_spec(o.model);
  spec.sun_direction = sun;
  spec.ground_albedo = o.ground_albedo;
  spec.nits_per_unit = o.nits_per_unit;
  spec.threads = c.threads;
  const IesSky ies = ies_condition(o.ies_sky);
  DaylightOptions dl;
  dl.day_of_year = o.day_of_year;
  // Why Kasten–Young: RP-21's secant air mass diverges towards the horizon; KY 1989 stays finite.
  dl.air_mass = AirMassModel::kKastenYoung1989;
  const double factor = SkyModel(spec.sky, sun).horizontal_factor_sr();
  std::string scale_rule;
  if (o.zenith_luminance) {
    spec.zenith_luminance_nits = *o.zenith_luminance;
    scale_rule = "--zenith-luminance";
  } else {
    const double e_sky = o.sky_illuminance ? *o.sky_illuminance : ies_sky_horizontal_lux(ies, alpha);
    scale_rule = o.sky_illuminance ? "--sky-illuminance" : "IES RP-21 " + o.ies_sky + " sky illuminance";
    spec.zenith_luminance_nits = factor > 0.0 ? e_sky / factor : 0.0;
  }
  const double e_dn = o.no_sun ? 0.0 : o.sun_illuminance ? *o.sun_illuminance : ies_direct_normal_lux(ies, alpha, dl);
  const double diameter = o.sun_diameter_deg ? *o.sun_diameter_deg * kDeg
                          : o.day_of_year ? sun_angular_diameter_rad(earth_sun_distance_au(*o.day_of_year))
                                          : sun_angular_diameter_rad();
  if (!(diameter > 0.0 && diameter < 20.0 * kDeg)) throw UsageError("--sun-diameter-deg must be within 0…20");
  spec.sun_angular_radius_rad = diameter / 2.0;
  spec.sun_direct_normal_lux = e_dn * o.defects.sun_scale;

  int w = 0, h = 0;
  const LayoutKind kind = parse_layout(o.layout);
  default_size(kind, o.width, &w, &h);
  const Layout layout(kind, w, h);
  Image img;
  const SkyTruth t = render_sky(layout, spec, &img);
  img.meta.orientation_deg = orientation;
  if (o.defects.any()) apply_defects(layout, o.defects, t.ground_luminance_nits / o.nits_per_unit, &img);
  WriteOptions wo;
  wo.half = !o.float_out;
  wo.compression = o.compression;
  for (const auto& n : write_image(out, img, wo)) cli::note(n);
  out.commit();

  LightsDocument doc;
  doc.probe.file = o.output;
  doc.probe.layout = std::string(layout_name(kind));
  doc.probe.width = w;
  doc.probe.height = h;
  doc.probe.nits_per_unit = o.nits_per_unit;
  doc.probe.nits_rule = "file-probe:nitsPerUnit";
  doc.probe.orientation_deg = orientation;
  if (e_dn > 0.0) {
    Light sun_light;
    sun_light.kind = "sun";
    sun_light.direction = sun;
    double unused = 0.0;
    azimuth_elevation_deg(sun, &sun_light.azimuth_deg, &unused);  // wrapped into (−180°, 180°]
    sun_light.elevation_deg = o.sun_elevation_deg;
    sun_light.illuminance_lux = e_dn;
    const auto wts = luminance_weights(Chromaticities{});
    const double y = wts[0] * spec.sun_rgb[0] + wts[1] * spec.sun_rgb[1] + wts[2] * spec.sun_rgb[2];
    for (int k = 0; k < 3; ++k) sun_light.rgb_irradiance[k] = e_dn / o.nits_per_unit * spec.sun_rgb[k] / y;
    sun_light.solid_angle_sr = t.sun_solid_angle_sr;
    sun_light.angular_radius_deg = diameter / 2.0 / kDeg;
    sun_light.pixels = t.sun_pixels;
    sun_light.peak_nits = e_dn / t.sun_solid_angle_sr;
    doc.lights.push_back(sun_light);
  }
  doc.sky_horizontal_lux = t.sky_horizontal_lux;
  json truth;
  truth["model"] = spec.sky.name();
  truth["scale_rule"] = scale_rule;
  truth["zenith_luminance_nits"] = spec.zenith_luminance_nits;
  truth["horizontal_factor_sr"] = t.horizontal_factor_sr;
  truth["sky_horizontal_lux"] = t.sky_horizontal_lux;
  truth["sun_direct_normal_lux"] = e_dn;
  truth["sun_horizontal_lux"] = e_dn * sun.y;
  truth["sun_compass_azimuth_deg"] = o.sun_azimuth_deg;
  truth["ground_albedo"] = o.ground_albedo;
  truth["ground_luminance_nits"] = t.ground_luminance_nits;
  truth["downward_illuminance_lux"] = t.ground_luminance_nits * 3.14159265358979323846;
  json d;
  d["sun_scale"] = o.defects.sun_scale;
  d["exposure_ev"] = o.defects.exposure_ev;
  d["noise_sigma"] = o.defects.noise_sigma;
  d["clip_max"] = o.defects.clip_max;
  d["buildings_deg"] = o.defects.buildings_deg;
  d["trees_fraction"] = o.defects.trees_fraction;
  d["seed"] = o.defects.seed;
  d["half_float"] = !o.float_out;
  truth["defects"] = d;
  doc.extra["truth"] = truth;
  doc.append_history("probe-sky", cli::command_line());
  if (o.truth) write_lights(*o.truth, doc);

  if (c.json) {
    json j = truth;
    j["output"] = o.output;
    j["layout"] = doc.probe.layout;
    j["width"] = w;
    j["height"] = h;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << o.output << ": " << spec.sky.name() << " sky, sun at " << o.sun_elevation_deg << " deg elevation, "
              << o.sun_azimuth_deg << " deg azimuth; " << layout_name(kind) << " " << w << "x" << h << "\n"
              << "  sky " << t.sky_horizontal_lux << " lx horizontal (L_z " << spec.zenith_luminance_nits
              << " cd/m2), sun " << e_dn << " lx normal, " << e_dn * sun.y << " lx horizontal\n";
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Render a standard sky model with a sun disk of exact energy, a ground and optional capture "
               "defects into a probe, with its ground truth.", "probe-sky"};
  app.add_option("-o,--output", o.output, "Output probe (.exr, .hdr, .pfm, .tif)")->required();
  app.add_option("--truth", o.truth, "Write the ground truth as a lights document (JSON)");
  app.add_option("--model", o.model, "Sky model: " + sky_spec_names())->capture_default_str();
  app.add_option("--sun-elevation", o.sun_elevation_deg, "Solar elevation (degrees)")->required();
  app.add_option("--sun-azimuth", o.sun_azimuth_deg, "Solar compass azimuth (degrees clockwise from north)")
      ->capture_default_str();
  auto* zl = app.add_option("--zenith-luminance", o.zenith_luminance, "Sky scale: zenith luminance (cd/m²)");
  auto* si = app.add_option("--sky-illuminance", o.sky_illuminance, "Sky scale: horizontal sky illuminance (lx)");
  zl->excludes(si);
  app.add_option("--ies-sky", o.ies_sky,
                 "IES RP-21 condition for the default scales: clear, partly-cloudy or overcast")
      ->check(CLI::IsMember({"clear", "partly-cloudy", "overcast"}))
      ->capture_default_str();
  auto* su = app.add_option("--sun-illuminance", o.sun_illuminance, "Direct normal illuminance of the sun (lx)");
  app.add_flag("--no-sun", o.no_sun, "No sun disk")->excludes(su);
  auto* sd = app.add_option("--sun-diameter-deg", o.sun_diameter_deg, "Angular diameter of the sun (default 0.533)");
  app.add_option("--day-of-year", o.day_of_year, "Day of year (1-366): the sun's size and E_xt from the Earth-Sun distance")
      ->check(CLI::Range(1, 366))
      ->excludes(sd);
  app.add_option("--ground-albedo", o.ground_albedo, "Lambertian ground albedo, lit by sun and sky")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--to", o.layout, "Output layout")->capture_default_str();
  app.add_option("--width", o.width, "Width of the equivalent lat-long map (cube faces W/4, balls W/2)")
      ->check(CLI::Range(8, 65536))
      ->capture_default_str();
  app.add_option("--nits-per-unit", o.nits_per_unit, "cd/m² per unit of pixel value (written as probe:nitsPerUnit)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--float", o.float_out, "EXR: 32-bit float channels (default half: the storage defect)");
  app.add_option("--compression", o.compression, "EXR compression")->capture_default_str();
  app.add_option("--sun-scale", o.defects.sun_scale, "Defect: the sun's energy times this (under-exposure)")
      ->capture_default_str();
  app.add_option("--exposure-ev", o.defects.exposure_ev, "Defect: the whole map times 2^EV")->capture_default_str();
  app.add_option("--noise", o.defects.noise_sigma, "Defect: relative Gaussian sensor noise per channel")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--clip", o.defects.clip_max, "Defect: clip channels at this pixel value (camera maximum)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--buildings-deg", o.defects.buildings_deg, "Defect: a skyline of buildings up to this elevation")
      ->check(CLI::Range(0.0, 89.0));
  app.add_option("--trees", o.defects.trees_fraction, "Defect: foliage hiding about this fraction of the low sky")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", o.defects.seed, "Seed of the noise, skyline and foliage")->capture_default_str();
  cli::add_common_options(app, o.common, cli::kReportOptions);
  app.add_option("--orientation", o.common.orientation_deg,
                 "Compass azimuth the map centre faces (default 0: north)");
  app.add_option("--threads", o.common.threads, "Worker threads (default 0: one per core)")
      ->check(CLI::NonNegativeNumber);
  return cli::run(app, argc, argv, [&] { return run_sky(o); });
}
