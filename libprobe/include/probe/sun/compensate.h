// Sun compensation (Valiev et al. §4, first method; docs/formulas.md §11): decide whether an
// extracted light is the sun and under-estimated, and scale it so that its horizontal illuminance
// is R × the sky's (the cut map's upper hemisphere). Invariant: only illuminance and rgb_irradiance
// of the one light change, by one common factor; its direction, colour and every other light stay.
#pragma once

#include "probe/photometry/lights.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace probe {

// Sky models with an absolute sun, whose sun : sky horizontal ratio depends on solar altitude
// (IES RP-21-1984 eqs. (19), (20), (22); docs/formulas.md §4,
// tests/data/reference/sun_sky_ratio.tsv).
enum class RatioModel {
  kIesClear,         // IES RP-21 clear: E_dn = E_xt exp(−0.21 m), E_kh = 0.8 + 15.5 √sin α klx
  kIesPartlyCloudy,  // IES RP-21 partly cloudy: exp(−0.80 m), 0.3 + 45 sin α klx
  kGenskyClear,      // Radiance gensky +s: CIE 1973 clear sky, T = 2.45, its sun (photometric)
};
// Why Kasten–Young 1989 for m, not RP-21's 1/sin α: the secant diverges towards the horizon,
// where it gives 3.6 % less ratio at 10° and 22 % less at 5°; above 20° the two agree within
// 0.5 % (docs/formulas.md §4's table).
// probe-sky renders its IES sun with the same air mass.

// "ies-clear", "ies-partly-cloudy", "gensky-clear".
std::string_view ratio_model_name(RatioModel model);
// Throws UsageError listing the names; CIE distributions and overcast skies are refused with
// the reason (they have no absolute sun, or no direct sun).
RatioModel parse_ratio_model(std::string_view name);
std::string ratio_model_names();

// Where the target ratio comes from: a fixed R (the paper's 4) or a model at the sun's altitude.
struct RatioChoice {
  std::optional<double> fixed;               // > 0
  RatioModel model = RatioModel::kIesClear;
  std::optional<int> day_of_year;            // IES models: E_xt at this day's Earth–Sun distance
  std::string describe() const;              // "fixed" or the model's name
};

// Target sun : sky horizontal illuminance ratio for a sun at elevation_deg (degrees, > 0; a
// model's altitude is clamped to 90°). Throws UsageError for elevation ≤ 0.
double target_sun_sky_ratio(const RatioChoice& ratio, double elevation_deg);

enum class CompensateMode {
  kAuto,   // compensate when the light is the sun and under-estimated
  kForce,  // compensate the sun (or the light chosen) whatever the checks say
  kOff,    // report what auto would do, change nothing
};
std::string_view compensate_mode_name(CompensateMode mode);
CompensateMode parse_compensate_mode(std::string_view name);

// Thresholds of auto's checks, with why they are what they are in compensate.cpp.
inline constexpr double kAutoMinElevationDeg = 5.0;  // lower suns: haze decides, no model does
inline constexpr double kSunMaxSpreadDeg = 3.0;      // probe-sun-extract's compactness bound
inline constexpr double kSunMaxBlueRatio = 1.25;     // b/r and g/r: neutral or warm
inline constexpr double kDaylightMinLux = 1000.0;    // a daylight sky with the sun up gives more

struct CompensateOptions {
  CompensateMode mode = CompensateMode::kAuto;
  RatioChoice ratio;
  std::optional<int> light;   // index into the document's lights; default: the first "sun"
  double auto_below = 0.5;    // auto: under-estimated when ratio < auto_below × target
};

// One criterion of the decision.
struct CompensateCheck {
  std::string name;    // kind, elevation, size, colour, daylight, under-estimated, feasible
  bool passed = false;
  std::string detail;  // the figures and the threshold, in words
};

struct Compensation {
  CompensateMode mode = CompensateMode::kAuto;
  int light = -1;               // index of the light considered; −1: none
  bool is_sun = false;          // passed kind, elevation, size, colour, daylight
  bool under_estimated = false;
  bool auto_would = false;      // auto's verdict: compensate
  bool applied = false;         // the document was (or is to be) changed
  // "compensated", "forced", "left-alone", "refused", "no-sun", "report-only"
  std::string decision;
  std::string reason;           // one sentence saying why
  std::vector<CompensateCheck> checks;
  bool calibrated = false;      // nits rule other than default-179: absolute checks apply
  double elevation_deg = 0;
  double sky_horizontal_lux = 0;   // of the cut map
  std::string ratio_source;        // "fixed" or a model name
  double target_ratio = 0;
  double normal_lux_before = 0, normal_lux_after = 0;          // E⊥
  double horizontal_lux_before = 0, horizontal_lux_after = 0;  // E⊥ sin(elevation)
  double ratio_before = 0, ratio_after = 0;                    // sun : sky horizontal
  double scale = 1;                                            // after / before

  // Every field, for --json and the lights' history (light as its 1-based number).
  nlohmann::ordered_json to_json() const;
};

// The decision for doc's sun (or options.light) against a sky of sky_horizontal_lux (the cut
// map's upper hemisphere, lx). Throws UsageError for an options.light out of range, and
// DataError naming lights_path when force has nothing it can scale: no light of kind "sun", a
// light at or below the horizon, or a light without illuminance. Baked lights (in the map
// already) are never the sun it looks for; options.light naming one is a UsageError.
Compensation decide_compensation(const LightsDocument& doc, double sky_horizontal_lux,
                                 const CompensateOptions& options, const std::string& lights_path);

// Applies a decision with applied set: the light's illuminance_lux and rgb_irradiance times
// scale (a light without colour becomes neutral), extra["compensation"] records it; and the
// document's sky becomes the measured one either way.
void apply_compensation(const Compensation& c, LightsDocument* doc);

}  // namespace probe
