#include "probe/photometry/lights.h"

#include "probe/core/error.h"
#include "probe/io/image_io.h"
#include "probe/core/json_text.h"
#include "probe/core/limits.h"
#include "probe/core/text_file.h"
#include "probe/version.h"
#include "probe/core/math.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>

namespace probe {
namespace {

using json = nlohmann::ordered_json;
// Why 1e20: the sun gives 1.3e5 lx at normal incidence; tools scale a light by ratios, divide it
// by a pixel's solid angle (1e-8 sr at 16k) and by nits per unit, and write 32-bit floats (at
// most 3.4e38): values above this bound make Inf pixels and null JSON, never a real light.
constexpr double kMaxLightValue = 1e20;

double get_number(const json& j, const char* key, const std::string& where, const std::string& path) {
  const auto& v = j.at(key);
  if (!v.is_number()) throw DataError(path, where + "." + key + " must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw DataError(path, where + "." + key + " must be finite");
  return x;
}

// Moves the known keys out of `j` into typed fields by calling `take(key)`; what remains is extra.
template <typename F>
json split_known(const json& j, std::initializer_list<const char*> known, F&& take) {
  json extra = json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool is_known = false;
    for (const char* k : known) is_known = is_known || it.key() == k;
    if (is_known) take(it.key());
    else extra[it.key()] = it.value();
  }
  return extra;
}

Light parse_light(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_object()) throw DataError(path, where + " must be an object");
  Light l;
  bool has_dir = false, has_angles = false;
  l.extra = split_known(
      j, {"type", "kind", "azimuth_deg", "elevation_deg", "direction", "illuminance_lux", "rgb_irradiance",
          "solid_angle_sr", "angular_radius_deg", "pixels", "peak_nits", "saturated", "baked"},
      [&](const std::string& k) {
        const json& v = j.at(k);
        if (k == "type" || k == "kind") {
          if (!v.is_string()) throw DataError(path, where + "." + k + " must be a string");
          (k == "type" ? l.type : l.kind) = v.get<std::string>();
        } else if (k == "direction" || k == "rgb_irradiance") {
          if (!v.is_array() || v.size() != 3) throw DataError(path, where + "." + k + " must be 3 numbers");
          double x[3];
          for (int i = 0; i < 3; ++i) {
            if (!v[i].is_number()) throw DataError(path, where + "." + k + " must be 3 numbers");
            x[i] = v[i].get<double>();
            if (!std::isfinite(x[i])) throw DataError(path, where + "." + k + " must be 3 finite numbers");
            if (k == "rgb_irradiance" && !(x[i] >= 0.0 && x[i] <= kMaxLightValue))
              throw DataError(path, where + ".rgb_irradiance must be 3 numbers within 0…1e20");
          }
          if (k == "direction") {
            l.direction = Vec3(x[0], x[1], x[2]);
            has_dir = true;
          } else {
            l.rgb_irradiance = {x[0], x[1], x[2]};
          }
        } else if (k == "pixels") {
          if (!v.is_number_integer()) throw DataError(path, where + ".pixels must be an integer");
          l.pixels = v.get<int>();
        } else if (k == "saturated" || k == "baked") {
          if (!v.is_boolean()) throw DataError(path, where + "." + k + " must be true or false");
          (k == "saturated" ? l.saturated : l.baked) = v.get<bool>();
        } else {
          const double x = get_number(j, k.c_str(), where, path);
          if (k == "azimuth_deg") l.azimuth_deg = x, has_angles = true;
          else if (k == "elevation_deg") l.elevation_deg = x, has_angles = true;
          else if (k == "illuminance_lux") l.illuminance_lux = x;
          else if (k == "solid_angle_sr") l.solid_angle_sr = x;
          else if (k == "angular_radius_deg") l.angular_radius_deg = x;
          else if (k == "peak_nits") l.peak_nits = x;
        }
      });
  if (l.type != "directional") throw DataError(path, where + ".type \"" + l.type + "\" is not supported (directional)");
  if (!has_dir && !has_angles) throw DataError(path, where + " has neither direction nor azimuth/elevation");
  if (has_dir) {
    const double len = l.direction.length();
    // Why 2 %: hand-written or rounded files (the example of docs/conventions.md has two
    // decimals) are fine.
    if (!(std::fabs(len - 1.0) < 0.02)) throw DataError(path, where + ".direction is not a unit vector");
    l.direction /= len;
    double az = 0, el = 0;
    azimuth_elevation_deg(l.direction, &az, &el);
    if (has_angles) {
      // Why 1°: two-decimal directions are off by up to ~0.5°; a real disagreement (a swapped
      // sign, compass azimuth given for map azimuth) is tens of degrees.
      const Vec3 d = direction_from_deg(l.azimuth_deg, l.elevation_deg);
      if (d.dot(l.direction) < std::cos(1.0 * kDeg))
        throw DataError(path, where + ".direction disagrees with azimuth_deg/elevation_deg");
    }
    l.azimuth_deg = az;
    l.elevation_deg = el;
  } else {
    // Why refuse: an elevation beyond ±90° names another direction (99° is azimuth −161°,
    // elevation 81°), which the document would then read back as other angles.
    if (!(l.elevation_deg >= -90.0 && l.elevation_deg <= 90.0))
      throw DataError(path, where + ".elevation_deg must be within [-90, 90]");
    l.direction = direction_from_deg(l.azimuth_deg, l.elevation_deg);
  }
  if (l.illuminance_lux < 0.0) throw DataError(path, where + ".illuminance_lux is negative");
  if (l.illuminance_lux > kMaxLightValue) throw DataError(path, where + ".illuminance_lux is above 1e20 lx");
  return l;
}

json light_json(const Light& l) {
  json j;
  j["type"] = l.type;
  j["kind"] = l.kind;
  j["azimuth_deg"] = l.azimuth_deg;
  j["elevation_deg"] = l.elevation_deg;
  j["direction"] = {l.direction.x, l.direction.y, l.direction.z};
  j["illuminance_lux"] = l.illuminance_lux;
  j["rgb_irradiance"] = {l.rgb_irradiance[0], l.rgb_irradiance[1], l.rgb_irradiance[2]};
  j["solid_angle_sr"] = l.solid_angle_sr;
  j["angular_radius_deg"] = l.angular_radius_deg;
  j["pixels"] = l.pixels;
  j["peak_nits"] = l.peak_nits;
  j["saturated"] = l.saturated;
  if (l.baked) j["baked"] = true;
  for (auto it = l.extra.begin(); it != l.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

}  // namespace

Vec3 direction_from_deg(double azimuth_deg, double elevation_deg) {
  const double p = azimuth_deg * kDeg, e = elevation_deg * kDeg;
  return Vec3(std::sin(p) * std::cos(e), std::sin(e), -std::cos(p) * std::cos(e));
}

void azimuth_elevation_deg(const Vec3& d, double* azimuth_deg, double* elevation_deg) {
  const double h = std::hypot(d.x, d.z);
  *elevation_deg = std::atan2(d.y, h) / kDeg;
  double az = h > 0.0 ? std::atan2(d.x, -d.z) / kDeg : 0.0;
  if (az <= -180.0) az += 360.0;
  *azimuth_deg = az;
}

double Light::horizontal_illuminance_lux() const {
  return elevation_deg > 0.0 ? illuminance_lux * std::sin(elevation_deg * kDeg) : 0.0;
}

double LightsDocument::lights_horizontal_lux() const {
  double e = 0.0;
  for (const Light& l : lights)
    if (!l.baked) e += l.horizontal_illuminance_lux();
  return e;
}

void LightsDocument::append_history(const std::string& tool, const std::vector<std::string>& args,
                                    const json& details) {
  json h;
  h["tool"] = tool;
  h["version"] = kVersion;
  h["args"] = args;
  for (auto it = details.begin(); it != details.end(); ++it) h[it.key()] = it.value();
  history.push_back(std::move(h));
}

LightsDocument parse_lights(const std::string& text, const std::string& path) {
  if (text.size() > kMaxTextBytes)
    throw DataError(path, "a lights document longer than the limit of " + std::to_string(kMaxTextBytes) + " bytes");
  check_json_depth(text, kMaxJsonDepth, path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw DataError(path, std::string("not a lights JSON document: ") + e.what());
  }
  if (!j.is_object()) throw DataError(path, "a lights document must be a JSON object");
  if (!j.contains("format") || j["format"] != kLightsFormat)
    throw DataError(path, std::string("not a lights document: \"format\" must be \"") + kLightsFormat + "\"");
  LightsDocument doc;
  try {
    doc.extra = split_known(j, {"format", "probe", "lights", "horizontal_illuminance_lux", "history"},
                            [&](const std::string& k) {
      const json& v = j.at(k);
      if (k == "probe") {
        if (!v.is_object()) throw DataError(path, "probe must be an object");
        LightsProbe& p = doc.probe;
        p.extra = split_known(v, {"file", "layout", "width", "height", "nits_per_unit", "nits_rule", "orientation_deg"},
                              [&](const std::string& pk) {
          const json& x = v.at(pk);
          if (pk == "file") p.file = x.get<std::string>();
          else if (pk == "layout") p.layout = x.get<std::string>();
          else if (pk == "nits_rule") p.nits_rule = x.get<std::string>();
          else if (pk == "width") p.width = x.get<int>();
          else if (pk == "height") p.height = x.get<int>();
          else if (pk == "nits_per_unit") {
            p.nits_per_unit = get_number(v, "nits_per_unit", "probe", path);
            if (!(p.nits_per_unit > 0.0)) throw DataError(path, "probe.nits_per_unit must be positive");
          }
          else if (pk == "orientation_deg") p.orientation_deg = get_number(v, "orientation_deg", "probe", path);
        });
      } else if (k == "lights") {
        if (!v.is_array()) throw DataError(path, "lights must be an array");
        if (v.size() > kMaxLights)
          throw DataError(path, std::to_string(v.size()) + " lights, more than the limit of " +
                                    std::to_string(kMaxLights));
        for (std::size_t i = 0; i < v.size(); ++i)
          doc.lights.push_back(parse_light(v[i], "lights[" + std::to_string(i) + "]", path));
      } else if (k == "horizontal_illuminance_lux") {
        if (v.is_object() && v.contains("sky") && v["sky"].is_number()) {
          doc.sky_horizontal_lux = v["sky"].get<double>();
          if (!(*doc.sky_horizontal_lux >= 0.0 && std::isfinite(*doc.sky_horizontal_lux)))
            throw DataError(path, "horizontal_illuminance_lux.sky must be a finite number >= 0");
        }
      } else if (k == "history") {
        if (!v.is_array()) throw DataError(path, "history must be an array");
        doc.history = v;
      }
    });
  } catch (const json::exception& e) {
    throw DataError(path, std::string("malformed lights document: ") + e.what());
  }
  return doc;
}

std::string dump_lights(const LightsDocument& doc) {
  json j;
  j["format"] = kLightsFormat;
  json p;
  p["file"] = doc.probe.file;
  p["layout"] = doc.probe.layout;
  p["width"] = doc.probe.width;
  p["height"] = doc.probe.height;
  p["nits_per_unit"] = doc.probe.nits_per_unit;
  p["nits_rule"] = doc.probe.nits_rule;
  p["orientation_deg"] = doc.probe.orientation_deg;
  for (auto it = doc.probe.extra.begin(); it != doc.probe.extra.end(); ++it) p[it.key()] = it.value();
  j["probe"] = p;
  j["lights"] = json::array();
  for (const Light& l : doc.lights) j["lights"].push_back(light_json(l));
  const double lights = doc.lights_horizontal_lux();
  if (doc.sky_horizontal_lux) {
    j["horizontal_illuminance_lux"] = {{"sky", *doc.sky_horizontal_lux}, {"lights", lights},
                                       {"total", *doc.sky_horizontal_lux + lights}};
  } else {
    j["horizontal_illuminance_lux"] = {{"lights", lights}};
  }
  j["history"] = doc.history;
  for (auto it = doc.extra.begin(); it != doc.extra.end(); ++it) j[it.key()] = it.value();
  return json_text(j, 2) + "\n";
}

LightsDocument read_lights(const std::string& path) {
  const std::string text = read_text_file(path, kMaxTextBytes);
  if (text.empty()) throw DataError(path, "empty file");
  return parse_lights(text, path);
}

void write_lights(AtomicOutput& out, const LightsDocument& doc) { write_text(out, dump_lights(doc)); }

void write_lights(const std::string& path, const LightsDocument& doc) {
  if (path == "-") {
    const std::string text = dump_lights(doc);
    std::cout << text << std::flush;
    if (!std::cout) throw IoError(kExitIo, "-", "cannot write standard output");
    return;
  }
  AtomicOutput out(path);
  write_lights(out, doc);
  out.commit();
}

}  // namespace probe
