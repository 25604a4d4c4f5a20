// probe-sky's pipeline (probe/pipeline/sky.h).
#include "probe/pipeline/sky.h"

#include "probe/capture/capture_context.h"
#include "probe/capture/capture_stamp.h"
#include "probe/capture/instant.h"
#include "probe/capture/place.h"
#include "probe/capture/solar_position.h"
#include "probe/colour/colorspace.h"
#include "probe/core/error.h"
#include "probe/core/math.h"
#include "probe/core/limits.h"
#include "probe/core/number_format.h"
#include "probe/io/image_io.h"
#include "probe/photometry/lights.h"
#include "probe/sky/daylight.h"

#include <cmath>
#include <sstream>

namespace probe {
namespace {

IesSky ies_condition(const std::string& s) {
  return s == "clear" ? IesSky::kClear : s == "partly-cloudy" ? IesSky::kPartlyCloudy : IesSky::kOvercast;
}

// The sun placed by a place and a time: where, when, and the SPA's answer.
struct SunFromTime {
  Place place;
  Site site;
  ParsedTime time;
  SolarPosition position;
  int day_of_year = 1;
};

// Resolves --place or --lat/--lon and --time, and computes the apparent solar position. A sun
// below the horizon is a usage error: the sky models are daytime skies.
SunFromTime sun_from_place_and_time(const SkyJob& o) {
  SunFromTime s;
  std::string how;
  s.place = *resolve_capture_place({o.place, o.lat, o.lon}, ImageMeta{}, &how);  // given: run_sky checked
  s.site = capture_site(s.place, o.elevation_m);
  const std::string zone = resolve_time_zone(o.tz, s.place);
  // Why: coordinates carry no zone, and the library's "give a time zone" does not name the option.
  // (Read as UTC only to tell a local time, which comes back with the zone, from Z or an offset.)
  if (zone.empty() && !parse_time(*o.time, "UTC").zone.empty())
    throw UsageError("--time " + *o.time + " is a local time and " + place_label(s.place) +
                     " has no time zone: give --tz ZONE, or Z or an offset (+03:00)");
  // Why no --ambiguous: clocks go back at night, when there is no daytime sky to render.
  s.time = parse_time(*o.time, zone);
  s.position = solar_position(s.time.utc, s.site);
  s.day_of_year = day_of_year(s.time.utc);
  const double elevation = 90.0 - s.position.zenith_deg;
  if (elevation < 0.0)
    throw UsageError("the sun is below the horizon at " + format_iso8601(s.time.utc) + " in " +
                     place_label(s.place) + " (elevation " + format_fixed(elevation, 2) +
                     " degrees); probe-sky renders daytime skies");
  return s;
}

ReportJson place_and_time_ReportJson(const SunFromTime& s, const std::string& input_time) {
  ReportJson place;
  place["label"] = place_label(s.place);
  if (s.place.geonames_id != 0) {
    place["name"] = s.place.name;
    place["country_code"] = s.place.country_code;
    place["geonames_id"] = s.place.geonames_id;
  }
  place["latitude_deg"] = s.site.latitude_deg;
  place["longitude_deg"] = s.site.longitude_deg;
  place["elevation_m"] = s.site.elevation_m;
  if (!s.place.time_zone.empty()) place["time_zone"] = s.place.time_zone;
  ReportJson time;
  time["input"] = input_time;
  time["utc"] = format_iso8601(s.time.utc);
  time["utc_offset_s"] = s.time.utc_offset_s;
  if (!s.time.zone.empty()) {
    time["time_zone"] = s.time.zone;
    time["zone_abbreviation"] = s.time.abbreviation;
  }
  const SolarPosition& p = s.position;
  ReportJson sun;
  sun["algorithm"] = "NREL SPA, apparent (refracted) topocentric position";
  sun["elevation_deg"] = 90.0 - p.zenith_deg;
  sun["azimuth_deg"] = p.azimuth_deg;
  sun["true_elevation_deg"] = 90.0 - p.true_zenith_deg;
  sun["refraction_deg"] = p.refraction_deg;
  sun["pressure_hpa"] = s.site.pressure_hpa;
  sun["temperature_c"] = s.site.temperature_c;
  sun["earth_sun_distance_au"] = p.earth_sun_distance_au;
  sun["angular_radius_deg"] = p.angular_radius_deg;
  sun["delta_t_s"] = p.delta_t_s;
  return ReportJson{{"place", place}, {"time", time}, {"solar_position", sun}};
}

}  // namespace

SkyResult run_sky(const SkyJob& o, const Diagnostics& diag) {
  const bool by_time = o.time.has_value();
  if (!by_time && (o.place || o.lat || o.lon || o.elevation_m || o.tz))
    throw UsageError("--place, --lat, --lon, --elevation-m and --tz place the sun with --time");
  if (by_time && !o.place && !(o.lat && o.lon))
    throw UsageError("--time needs --place or both --lat and --lon");
  if (!by_time && !o.sun_elevation_deg)
    throw UsageError("give the sun's position: --sun-elevation DEG [--sun-azimuth DEG], or --place (or --lat "
                     "and --lon) and --time");
  for (double v : {o.sun_elevation_deg.value_or(0.0), o.sun_azimuth_deg.value_or(0.0), o.defects.exposure_ev})
    if (!std::isfinite(v)) throw UsageError("angles and exposures must be finite numbers");
  if (o.sun_elevation_deg && (*o.sun_elevation_deg < 0.0 || *o.sun_elevation_deg > 90.0))
    throw UsageError("--sun-elevation must be within 0…90 degrees");
  if (!(o.defects.sun_scale > 0.0)) throw UsageError("--sun-scale must be positive");
  std::optional<SunFromTime> when;
  if (by_time) when = sun_from_place_and_time(o);
  const double sun_elevation_deg = when ? 90.0 - when->position.zenith_deg : *o.sun_elevation_deg;
  const double sun_azimuth_deg = when ? when->position.azimuth_deg : o.sun_azimuth_deg.value_or(180.0);
  const std::optional<int> doy = when ? std::optional<int>(when->day_of_year) : o.day_of_year;
  OutputSet outputs;  // every output created now: an unwritable one fails early (73)
  AtomicOutput& out = *outputs.add(o.output, "-o");
  AtomicOutput* truth_out = o.truth ? outputs.add(*o.truth, "--truth") : nullptr;
  if (o.orientation_deg && !std::isfinite(*o.orientation_deg))
    throw UsageError("--orientation must be a finite number of degrees");
  const double orientation = o.orientation_deg.value_or(0.0);
  const double alpha = sun_elevation_deg * kDeg;
  const double map_azimuth = sun_azimuth_deg - orientation;  // compass = map + orientation
  const Vec3 sun = direction_from_deg(map_azimuth, sun_elevation_deg);

  SkyRenderSpec spec;
  spec.sky = parse_sky_spec(o.model);
  spec.sun_direction = sun;
  spec.ground_albedo = o.ground_albedo;
  spec.nits_per_unit = o.nits_per_unit;
  spec.threads = o.threads;
  spec.progress = o.progress;
  // The absolute scales follow the sky's type unless --ies-sky says otherwise: an overcast type
  // gets RP-21's overcast sky and no direct sun (--sun-illuminance gives it one).
  const IesSky ies = o.ies_sky ? ies_condition(*o.ies_sky) : ies_condition_of(spec.sky);
  const std::string ies_name(ies_condition_name(ies));
  const std::string daylight_rule = o.ies_sky ? "--ies-sky" : "the model's type (" + spec.sky.name() + ")";
  DaylightOptions dl;
  dl.day_of_year = doy;
  // Why Kasten–Young: RP-21's secant air mass diverges towards the horizon; KY 1989 stays finite.
  dl.air_mass = AirMassModel::kKastenYoung1989;
  const double factor = SkyModel(spec.sky, sun).horizontal_factor_sr();
  std::string scale_rule;
  if (o.zenith_luminance) {
    spec.zenith_luminance_nits = *o.zenith_luminance;
    scale_rule = "--zenith-luminance";
  } else {
    const double e_sky = o.sky_illuminance ? *o.sky_illuminance : ies_sky_horizontal_lux(ies, alpha);
    scale_rule = o.sky_illuminance ? "--sky-illuminance" : "IES RP-21 " + ies_name + " sky illuminance";
    spec.zenith_luminance_nits = factor > 0.0 ? e_sky / factor : 0.0;
  }
  const double e_dn = o.no_sun ? 0.0 : o.sun_illuminance ? *o.sun_illuminance : ies_direct_normal_lux(ies, alpha, dl);
  // Why SPA's distance with a time: it is the instant's, where the day-of-year series is good to
  // 3e-4 AU.
  const double diameter = o.sun_diameter_deg ? *o.sun_diameter_deg * kDeg
                          : when ? sun_angular_diameter_rad(when->position.earth_sun_distance_au)
                          : doy  ? sun_angular_diameter_rad(earth_sun_distance_au(*doy))
                                 : sun_angular_diameter_rad();
  if (!(diameter > 0.0 && diameter < 20.0 * kDeg)) throw UsageError("--sun-diameter-deg must be within 0…20");
  spec.sun_angular_radius_rad = diameter / 2.0;
  spec.sun_direct_normal_lux = e_dn * o.defects.sun_scale;

  int w = 0, h = 0;
  const LayoutKind kind = parse_layout(o.layout);
  default_size(kind, o.width, &w, &h);
  check_output_size(w, h, "--width");
  const Layout layout(kind, w, h);
  Image img;
  const SkyTruth t = render_sky(layout, spec, &img);
  img.meta.orientation_deg = orientation;
  // The place and time go into the file (OpenEXR / Radiance capture attributes), for the tools
  // that read them back (capture_time).
  if (when && !set_capture_metadata(when->time, when->site.latitude_deg, when->site.longitude_deg,
                                    o.elevation_m ? o.elevation_m : when->place.elevation_m, &img.meta))
    diag.warn("no capture date written: its year is outside 0000…9999");
  if (o.defects.any()) apply_defects(layout, o.defects, t.ground_luminance_nits / o.nits_per_unit, &img);
  // Why after rendering: the pixel values are products of many options (illuminances, the sun's
  // size, --nits-per-unit, --exposure-ev); what matters is that none left a float's range.
  for (int ch = 0; ch < 3; ++ch)
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
      if (!std::isfinite(img.plane(ch)[i]))
        throw UsageError("these options make pixel values beyond a 32-bit float's range (3.4e38): lower "
                         "--sun-illuminance, --sky-illuminance, --zenith-luminance or --exposure-ev, or raise "
                         "--nits-per-unit or --sun-diameter-deg");
  WriteOptions wo;
  wo.half = !o.float_out;
  wo.compression = o.compression;
  for (const auto& n : write_image(out, img, wo)) diag.note(n);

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
    sun_light.elevation_deg = sun_elevation_deg;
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
  ReportJson truth;
  truth["model"] = spec.sky.name();
  truth["scale_rule"] = scale_rule;
  truth["daylight"] = ies_name;
  truth["daylight_rule"] = daylight_rule;
  truth["sun_rule"] = o.no_sun              ? std::string("--no-sun")
                      : o.sun_illuminance ? std::string("--sun-illuminance")
                      : e_dn > 0.0        ? "IES RP-21 " + ies_name + " direct normal illuminance"
                                          : "none: RP-21's " + ies_name + " sky has no direct sun";
  truth["zenith_luminance_nits"] = spec.zenith_luminance_nits;
  truth["horizontal_factor_sr"] = t.horizontal_factor_sr;
  truth["sky_horizontal_lux"] = t.sky_horizontal_lux;
  truth["sun_direct_normal_lux"] = e_dn;
  truth["sun_horizontal_lux"] = e_dn * sun.y;
  truth["sun_elevation_deg"] = sun_elevation_deg;
  truth["sun_compass_azimuth_deg"] = sun_azimuth_deg;
  if (doy) truth["day_of_year"] = *doy;
  if (when) {
    const ReportJson extra = place_and_time_ReportJson(*when, *o.time);  // named: items() refers to it
    for (const auto& [key, value] : extra.items()) truth[key] = value;
  }
  truth["ground_albedo"] = o.ground_albedo;
  truth["ground_luminance_nits"] = t.ground_luminance_nits;
  truth["downward_illuminance_lux"] = t.ground_luminance_nits * kPi;
  ReportJson d;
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
  doc.append_history("probe-sky", o.command_line);
  if (truth_out) write_lights(*truth_out, doc);
  outputs.commit();

  SkyResult r;
  r.json = truth;
  r.json["output"] = o.output;
  r.json["layout"] = doc.probe.layout;
  r.json["width"] = w;
  r.json["height"] = h;
  std::ostringstream os;
  os << o.output << ": " << spec.sky.name() << " sky, sun at " << sun_elevation_deg << " deg elevation, "
     << sun_azimuth_deg << " deg azimuth; " << layout_name(kind) << " " << w << "x" << h << "\n";
  if (when)
    os << "  " << place_label(when->place) << " (" << format_fixed(when->site.latitude_deg, 5) << ", "
       << format_fixed(when->site.longitude_deg, 5) << ") at " << format_iso8601(when->time.utc)
       << (when->time.abbreviation.empty() ? "" : " (" + when->time.abbreviation + ")")
       << ": NREL SPA apparent position\n";
  os << "  sky " << t.sky_horizontal_lux << " lx horizontal (L_z " << spec.zenith_luminance_nits << " cd/m2), sun " << e_dn
     << " lx normal, " << e_dn * sun.y << " lx horizontal\n";
  r.text = os.str();
  return r;
}


}  // namespace probe
