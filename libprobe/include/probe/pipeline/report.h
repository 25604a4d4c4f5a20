// What every tool's report says about its probe, in the same words and keys: the JSON keys of
// the probe (layout, size, nits per unit and its rule, luminance weights, orientation), the text
// heading, and azimuths on the compass.
#pragma once

#include "probe/probe.h"

#include <nlohmann/json.hpp>

#include <string>

namespace probe {

using ReportJson = nlohmann::ordered_json;

// A map azimuth (degrees clockwise from the map's centre) on the compass, in [0, 360).
double compass_azimuth_deg(double map_azimuth_deg, double orientation_deg);

// layout, width, height, nits_per_unit, nits_rule, luminance_weights_source, orientation_deg.
void add_probe_keys(ReportJson* j, const Probe& p);

// "PATH (LAYOUT WxH, K cd/m² per unit: RULE" — without the closing parenthesis, which some
// tools follow with more.
std::string probe_heading(const Probe& p);

}  // namespace probe
