#include "probe/sun/compensate.h"
#include "probe/core/number_format.h"

#include "probe/sky/daylight.h"
#include "probe/core/error.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace probe {
namespace {

using json = nlohmann::ordered_json;

// Illuminance in words: whole lux from 100 lx up, 4 digits below.
std::string lux(double v) { return v >= 100.0 ? format_fixed(v, 0) : format_sig(v, 4); }

// The extraction's measure of a source's size: its energy-weighted RMS radius when recorded
// (probe-sun-extract's extra "spread_deg"), else the radius of a disk of its solid angle.
double light_size_deg(const Light& l, std::string* what) {
  const auto it = l.extra.find("spread_deg");
  if (it != l.extra.end() && it->is_number()) {
    *what = "spread";
    return it->get<double>();
  }
  *what = "angular radius";
  return l.angular_radius_deg;
}

}  // namespace

std::string_view ratio_model_name(RatioModel model) {
  switch (model) {
    case RatioModel::kIesClear: return "ies-clear";
    case RatioModel::kIesPartlyCloudy: return "ies-partly-cloudy";
    case RatioModel::kGenskyClear: return "gensky-clear";
  }
  return "?";
}

std::string ratio_model_names() { return "ies-clear, ies-partly-cloudy, gensky-clear"; }

RatioModel parse_ratio_model(std::string_view name) {
  for (RatioModel m : {RatioModel::kIesClear, RatioModel::kIesPartlyCloudy, RatioModel::kGenskyClear})
    if (name == ratio_model_name(m)) return m;
  const std::string n(name);
  if (n.rfind("cie", 0) == 0 && n.find("overcast") == std::string::npos)
    throw UsageError("--ratio-model " + n +
                     ": CIE skies (S 011 types, the 1973 clear sky) are relative luminance distributions "
                     "without an absolute sun, so they give no sun : sky ratio; use ies-clear (IES RP-21's "
                     "sun and sky, whose distribution is the CIE 1973 clear sky) or gensky-clear (Radiance "
                     "gensky +s, the CIE clear sky with gensky's sun)");
  if (n.find("overcast") != std::string::npos)
    throw UsageError("--ratio-model " + n + ": an overcast sky has no direct sun (its ratio is 0); models: " +
                     ratio_model_names());
  throw UsageError("--ratio-model " + n + ": unknown model; models: " + ratio_model_names());
}

std::string RatioChoice::describe() const {
  return fixed ? std::string("fixed") : std::string(ratio_model_name(model));
}

double target_sun_sky_ratio(const RatioChoice& ratio, double elevation_deg) {
  if (!(elevation_deg > 0.0)) throw UsageError("a sun at or below the horizon has no sun : sky ratio");
  if (ratio.fixed) return *ratio.fixed;
  const double alpha = std::min(elevation_deg, 90.0) * kDeg;
  DaylightOptions dl;
  dl.day_of_year = ratio.day_of_year;
  dl.air_mass = AirMassModel::kKastenYoung1989;
  switch (ratio.model) {
    case RatioModel::kIesClear: return ies_sun_sky_ratio(IesSky::kClear, alpha, dl);
    case RatioModel::kIesPartlyCloudy: return ies_sun_sky_ratio(IesSky::kPartlyCloudy, alpha, dl);
    case RatioModel::kGenskyClear: return gensky_clear_daylight(alpha).sun_sky_ratio();
  }
  return 0.0;
}

std::string_view compensate_mode_name(CompensateMode mode) {
  switch (mode) {
    case CompensateMode::kAuto: return "auto";
    case CompensateMode::kForce: return "force";
    case CompensateMode::kOff: return "off";
  }
  return "?";
}

CompensateMode parse_compensate_mode(std::string_view name) {
  for (CompensateMode m : {CompensateMode::kAuto, CompensateMode::kForce, CompensateMode::kOff})
    if (name == compensate_mode_name(m)) return m;
  throw UsageError("--mode " + std::string(name) + ": one of auto, force, off");
}

Compensation decide_compensation(const LightsDocument& doc, double sky_horizontal_lux,
                                 const CompensateOptions& o, const std::string& lights_path) {
  Compensation c;
  c.mode = o.mode;
  c.sky_horizontal_lux = sky_horizontal_lux;
  c.ratio_source = o.ratio.describe();
  // Why default-179 turns the absolute checks off: it is the rule for a probe nobody
  // calibrated (most published HDRIs), whose absolute level is arbitrary; every other rule
  // (an option, a lux meter, the file's own whiteLuminance, EXPOSURE or our attribute) is a
  // statement about cd/m².
  c.calibrated = doc.probe.nits_rule != "default-179";
  const bool force = o.mode == CompensateMode::kForce;

  if (o.light) {
    if (*o.light < 0 || *o.light >= static_cast<int>(doc.lights.size()))
      throw UsageError("--light " + std::to_string(*o.light + 1) + ": the lights document has " +
                       std::to_string(doc.lights.size()) + " light" + (doc.lights.size() == 1 ? "" : "s"),
                       lights_path);
    if (doc.lights[*o.light].baked)
      throw UsageError("--light " + std::to_string(*o.light + 1) +
                           " is baked into the map already (probe-compensate --bake): compensate the cut map's lights",
                       lights_path);
    c.light = *o.light;
  } else {
    for (std::size_t n = 0; n < doc.lights.size(); ++n)
      if (doc.lights[n].kind == "sun" && !doc.lights[n].baked) {
        c.light = static_cast<int>(n);
        break;
      }
  }
  if (c.light < 0) {
    std::string why = doc.lights.empty()
                          ? "the lights document has no lights"
                          : "no light of kind sun among " + std::to_string(doc.lights.size()) + " (light 1: " +
                                doc.lights[0].extra.value("kind_reason", doc.lights[0].kind) + ")";
    if (force)
      throw DataError(lights_path, "--mode force: " + why + "; name the light to compensate with --light N");
    c.decision = o.mode == CompensateMode::kOff ? "report-only" : "no-sun";
    c.reason = why + ": nothing to compensate";
    return c;
  }

  const Light& l = doc.lights[static_cast<std::size_t>(c.light)];
  c.elevation_deg = l.elevation_deg;
  c.normal_lux_before = l.illuminance_lux;
  c.horizontal_lux_before = l.horizontal_illuminance_lux();
  c.ratio_before = sky_horizontal_lux > 0.0 ? c.horizontal_lux_before / sky_horizontal_lux : 0.0;
  const std::string number = "light " + std::to_string(c.light + 1);
  if (force && !(l.elevation_deg > 0.0))
    throw DataError(lights_path, "--mode force: " + number + " is at or below the horizon (elevation " +
                                     format_fixed(l.elevation_deg, 2) + "°): it has no horizontal illuminance to scale");
  // Why every mode: a sun of 0 lx has no ratio to compare and no scale (×inf) to apply.
  if (!(l.illuminance_lux > 0.0))
    throw DataError(lights_path, (force ? "--mode force: " : "") + number + " has no illuminance to scale (lights[" +
                                     std::to_string(c.light) + "].illuminance_lux is 0 or missing)");
  if (force && !(sky_horizontal_lux > 0.0))
    throw DataError(lights_path, "--mode force: the cut map's sky is black: R × 0 would remove the sun");

  auto check = [&](const std::string& name, bool passed, const std::string& detail) {
    c.checks.push_back({name, passed, detail});
    return passed;
  };
  bool sun = true;
  // Is it the sun? The extraction's verdict first: it saw the pixels (compactness against the
  // other sources, contrast, dominance); the remaining checks redo what the document shows,
  // for documents written by hand or lights chosen with --light.
  if (o.light)
    sun &= check("kind", true, "chosen with --light (probe-sun-extract: " + l.kind +
                                   (l.extra.contains("kind_reason") ? ", " + l.extra.value("kind_reason", "") : "") + ")");
  else
    sun &= check("kind", true, "sun (probe-sun-extract: " + l.extra.value("kind_reason", "no reason recorded") + ")");
  // Why 5°: within a few degrees of the horizon the sun's light depends on the haze along a
  // path 10–30 air masses long, which no model here knows (IES clear: ratio 0.24 at 5°, 0.94 at
  // 10°); the sun behind the horizon has nothing to scale.
  sun &= check("elevation", l.elevation_deg >= kAutoMinElevationDeg,
               format_fixed(l.elevation_deg, 2) + "° " + (l.elevation_deg >= kAutoMinElevationDeg ? "≥" : "<") + " " +
                   format_fixed(kAutoMinElevationDeg, 0) + "°");
  std::string size_what;
  const double size = light_size_deg(l, &size_what);
  // Why 3°: the extraction's own bound for the sun (its glare in real probes stays within
  // ~1°; a lamp shade, a window or a cloud edge is wider).
  sun &= check("size", size <= kSunMaxSpreadDeg,
               size_what + " " + format_fixed(size, 2) + "° " + (size <= kSunMaxSpreadDeg ? "≤" : ">") + " " +
                   format_fixed(kSunMaxSpreadDeg, 0) + "°");
  const auto& rgb = l.rgb_irradiance;
  if (rgb[0] > 0.0) {
    const double blue = rgb[2] / rgb[0], green = rgb[1] / rgb[0];
    const bool warm = blue <= kSunMaxBlueRatio && green <= kSunMaxBlueRatio;
    // Why 1.25: the extraction's bound; the sun is neutral to red (low suns), the sky and
    // windows showing it are blue.
    sun &= check("colour", warm, "b/r " + format_fixed(blue, 2) + ", g/r " + format_fixed(green, 2) + (warm ? " ≤ " : ", above ") +
                                     format_fixed(kSunMaxBlueRatio, 2) + (warm ? ": neutral or warm" : ": sky or a window"));
  } else {
    sun &= check("colour", rgb[1] <= 0.0 && rgb[2] <= 0.0,
                 rgb[1] <= 0.0 && rgb[2] <= 0.0 ? "no colour recorded" : "no red: not sunlight");
  }
  if (c.calibrated) {
    // Why 1000 lx: with the sun up, RP-21 gives a clear sky 5.4 klx and an overcast one 2.1 klx
    // at 5° altitude, more higher up; rooms lit by lamps get 100–500 lx.
    const bool day = sky_horizontal_lux >= kDaylightMinLux;
    sun &= check("daylight", day,
                 "sky " + lux(sky_horizontal_lux) + " lx horizontal " + (day ? "≥ " : "< ") + lux(kDaylightMinLux) +
                     " lx (" + doc.probe.nits_rule + (day ? "): a daylight sky" : "): not a daylight sky, a lamp-lit room"));
  } else {
    check("daylight", true, "not checked: the probe is not calibrated (default-179), its lux are relative");
  }
  c.is_sun = sun;

  const bool above = l.elevation_deg > 0.0;
  c.target_ratio = above ? target_sun_sky_ratio(o.ratio, l.elevation_deg) : 0.0;
  const std::string target_words =
      o.ratio.fixed ? "the fixed ratio " + format_sig(c.target_ratio)
                    : "the " + c.ratio_source + " ratio " + format_sig(c.target_ratio) + " at " + format_fixed(l.elevation_deg, 1) + "°";
  if (above && sky_horizontal_lux > 0.0) {
    c.normal_lux_after = c.target_ratio * sky_horizontal_lux / std::sin(l.elevation_deg * kDeg);
    c.horizontal_lux_after = c.target_ratio * sky_horizontal_lux;
    c.ratio_after = c.target_ratio;
    c.scale = l.illuminance_lux > 0.0 ? c.normal_lux_after / l.illuminance_lux : INFINITY;
  } else {
    c.normal_lux_after = c.normal_lux_before;
    c.horizontal_lux_after = c.horizontal_lux_before;
    c.ratio_after = c.ratio_before;
  }
  // Is it under-estimated? Clipping lost energy for certain; otherwise only a ratio far below
  // the model says so. Why a factor (default 0.5): clear skies differ from the model by tens
  // of per cent (turbidity: gensky's clear sky gives 5.1 at 35° where IES gives 4.0; the
  // Earth–Sun distance ±3.3 %), while an under-exposed sun (the paper's 1 : 5) is far below.
  const double bar = o.auto_below * c.target_ratio;
  const std::size_t under_check = c.checks.size();
  if (!above || !(sky_horizontal_lux > 0.0)) {
    c.under_estimated = false;
    check("under-estimated", false, !above ? "below the horizon: no sun : sky ratio" : "the cut map's sky is black");
  } else if (l.saturated && c.ratio_before < c.target_ratio) {
    c.under_estimated = true;
    check("under-estimated", true, "saturated (clipped in the capture), ratio " + format_sig(c.ratio_before) + " < " + target_words);
  } else if (c.ratio_before < bar) {
    c.under_estimated = true;
    check("under-estimated", true, "ratio " + format_sig(c.ratio_before) + " < " + format_sig(o.auto_below, 3) + " × " + target_words);
  } else {
    c.under_estimated = false;
    check("under-estimated", false,
          "ratio " + format_sig(c.ratio_before) + (c.ratio_before >= c.target_ratio ? " ≥ " : " ≥ " + format_sig(o.auto_below, 3) + " × ") +
              target_words + (l.saturated ? " (saturated, but not below the target)" : ", not saturated"));
  }
  bool feasible = true;
  if (c.calibrated && above) {
    // Why E_xt at perihelion: no sun seen through an atmosphere is brighter than the sun
    // outside it (RP-21 eq. 15, 131.8 klx in early January).
    const double e_xt = extraterrestrial_illuminance_lux(2);
    feasible = check("feasible", c.normal_lux_after <= e_xt,
                     "the target needs " + lux(c.normal_lux_after) + " lx normal, " +
                         (c.normal_lux_after <= e_xt ? "within" : "more than") + " the sun outside the atmosphere (" +
                         lux(e_xt) + " lx)");
  }
  c.auto_would = c.is_sun && c.under_estimated && feasible;

  std::string auto_reason;
  if (!c.is_sun) {
    for (const auto& k : c.checks) {
      if (k.passed || k.name == "under-estimated") continue;
      auto_reason = number + (k.name == "elevation" ? " is too close to the horizon for the models" : " is not the sun") +
                    " (" + k.name + ": " + k.detail + ")";
      break;
    }
  } else if (!c.under_estimated) auto_reason = "the sun is not under-estimated (" + c.checks[under_check].detail + ")";
  else if (!feasible) auto_reason = "the target is not physical (" + c.checks.back().detail + ")";
  else auto_reason = "the sun is under-estimated (" + c.checks[under_check].detail + ")";

  switch (o.mode) {
    case CompensateMode::kAuto:
      c.applied = c.auto_would;
      c.decision = c.auto_would ? "compensated" : c.is_sun && !c.under_estimated ? "left-alone" : "refused";
      c.reason = auto_reason;
      break;
    case CompensateMode::kForce:
      c.applied = true;
      c.decision = "forced";
      c.reason = "--mode force: sun : sky " + format_sig(c.ratio_before) + " set to " + target_words +
                 (c.auto_would ? " (auto would too)" : " (auto would not: " + auto_reason + ")");
      break;
    case CompensateMode::kOff:
      c.applied = false;
      c.decision = "report-only";
      c.reason = std::string("--mode off: auto would ") + (c.auto_would ? "compensate" : "not compensate") + ": " + auto_reason;
      break;
  }
  if (!c.applied) {
    c.normal_lux_after = c.normal_lux_before;
    c.horizontal_lux_after = c.horizontal_lux_before;
    c.ratio_after = c.ratio_before;
    c.scale = 1.0;
  }
  return c;
}

void apply_compensation(const Compensation& c, LightsDocument* doc) {
  doc->sky_horizontal_lux = c.sky_horizontal_lux;
  if (!c.applied || c.light < 0) return;
  Light& l = doc->lights.at(static_cast<std::size_t>(c.light));
  const auto& rgb = l.rgb_irradiance;
  if (rgb[0] > 0.0 || rgb[1] > 0.0 || rgb[2] > 0.0) {
    for (double& v : l.rgb_irradiance) v *= c.scale;
  } else {
    // Why E/K in each channel: luminance weights sum to 1, so neutral RGB of E/K has luminance E/K.
    const double v = c.normal_lux_after / doc->probe.nits_per_unit;
    l.rgb_irradiance = {v, v, v};
  }
  l.illuminance_lux = c.normal_lux_after;
  json rec;
  rec["ratio_source"] = c.ratio_source;
  rec["target_ratio"] = c.target_ratio;
  rec["scale"] = c.scale;
  rec["illuminance_lux_before"] = c.normal_lux_before;
  rec["sky_horizontal_lux"] = c.sky_horizontal_lux;
  rec["decision"] = c.decision;
  l.extra["compensation"] = rec;
}

json Compensation::to_json() const {
  json j;
  j["mode"] = std::string(compensate_mode_name(mode));
  j["light"] = light >= 0 ? json(light + 1) : json(nullptr);
  j["decision"] = decision;
  j["reason"] = reason;
  j["is_sun"] = is_sun;
  j["under_estimated"] = under_estimated;
  j["auto_would_compensate"] = auto_would;
  j["calibrated"] = calibrated;
  json checks = json::array();
  for (const auto& k : this->checks) checks.push_back({{"name", k.name}, {"passed", k.passed}, {"detail", k.detail}});
  j["checks"] = checks;
  j["elevation_deg"] = round_sig6(elevation_deg);
  j["sky_horizontal_lux"] = round_sig6(sky_horizontal_lux);
  j["ratio"] = {{"source", ratio_source}, {"target", round_sig6(target_ratio)}};
  j["before"] = {{"illuminance_lux", round_sig6(normal_lux_before)},
                 {"horizontal_illuminance_lux", round_sig6(horizontal_lux_before)},
                 {"sun_sky_ratio", round_sig6(ratio_before)}};
  j["after"] = {{"illuminance_lux", round_sig6(normal_lux_after)},
                {"horizontal_illuminance_lux", round_sig6(horizontal_lux_after)},
                {"sun_sky_ratio", round_sig6(ratio_after)}};
  j["scale"] = round_sig6(scale);
  return j;
}

}  // namespace probe
