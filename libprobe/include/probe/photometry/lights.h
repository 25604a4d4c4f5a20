// The lights document that passes between tools (format "probe-lights/1", docs/conventions.md):
// directional lights extracted from or added to a probe, with the probe they belong to and a
// history. Unknown keys, at any level we model, survive a read–modify–write.
#pragma once

#include "probe/core/layout.h"

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace probe {

class AtomicOutput;

inline constexpr const char* kLightsFormat = "probe-lights/1";

// Direction (world frame, docs/conventions.md) of map azimuth φ and elevation e, both in degrees.
Vec3 direction_from_deg(double azimuth_deg, double elevation_deg);
// Map azimuth in (−180°, 180°] and elevation in [−90°, 90°] of a direction (need not be unit).
void azimuth_elevation_deg(const Vec3& d, double* azimuth_deg, double* elevation_deg);

struct Light {
  std::string type = "directional";
  std::string kind = "sun";             // "sun" or "bright-source"
  double azimuth_deg = 0.0;             // map azimuth (docs/conventions.md), not compass
  double elevation_deg = 0.0;
  Vec3 direction{0.0, 1.0, 0.0};        // unit, world frame; consistent with the angles
  double illuminance_lux = 0.0;         // on a surface facing the light (normal incidence)
  std::array<double, 3> rgb_irradiance{0.0, 0.0, 0.0};  // pixel units × sr
  double solid_angle_sr = 0.0;
  double angular_radius_deg = 0.0;
  int pixels = 0;
  double peak_nits = 0.0;
  bool saturated = false;
  // In the map already (probe-compensate --bake): kept for what it was, never a live light. Every
  // consumer skips it, and it adds nothing to lights_horizontal_lux(). Written only when true.
  bool baked = false;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();  // keys we do not model

  // Horizontal illuminance it adds: E⊥ · sin(elevation), 0 below the horizon (docs/conventions.md).
  double horizontal_illuminance_lux() const;
};

struct LightsProbe {
  std::string file;
  std::string layout;
  int width = 0, height = 0;
  double nits_per_unit = 179.0;
  std::string nits_rule = "default-179";
  double orientation_deg = 0.0;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

struct LightsDocument {
  LightsProbe probe;
  std::vector<Light> lights;
  // Horizontal illuminance (lux) of the cut map's sky, of the lights, and their sum, if known.
  std::optional<double> sky_horizontal_lux;
  nlohmann::ordered_json history = nlohmann::ordered_json::array();
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();

  double lights_horizontal_lux() const;  // of the live (not baked) lights
  // Adds {"tool", "version", "args"} (and any fields of `details`) to history.
  void append_history(const std::string& tool, const std::vector<std::string>& args,
                      const nlohmann::ordered_json& details = nlohmann::ordered_json::object());
};

// Parses a lights document; `path` names it in errors (DataError: not JSON, wrong format, a
// field of the wrong type, a direction that is not unit or disagrees with its angles, a number
// that is not finite or out of its range, more than the limits of probe/core/limits.h).
LightsDocument parse_lights(const std::string& text, const std::string& path);
// Serialises it (pretty-printed, keys in the documented order, then unknown keys).
std::string dump_lights(const LightsDocument& doc);

// Files ("-" = stdin / stdout). Writing is atomic. IoError 66 / 73 / 74 as the contract says.
// Reading refuses (DataError) a document beyond the limits of probe/core/limits.h: kMaxTextBytes,
// kMaxJsonDepth levels, kMaxLights lights.
LightsDocument read_lights(const std::string& path);
void write_lights(const std::string& path, const LightsDocument& doc);
// Into an output made earlier (probe/io/image_io.h), without committing it.
void write_lights(AtomicOutput& out, const LightsDocument& doc);

}  // namespace probe
