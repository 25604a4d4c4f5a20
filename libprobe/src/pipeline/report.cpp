// What every tool's report says about its probe (probe/pipeline/report.h).
#include "probe/pipeline/report.h"

#include "probe/core/number_format.h"

#include <cmath>

namespace probe {

double compass_azimuth_deg(double map_azimuth_deg, double orientation_deg) {
  return std::fmod(map_azimuth_deg + orientation_deg + 720.0, 360.0);
}

void add_probe_keys(ReportJson* j, const Probe& p) {
  (*j)["layout"] = std::string(layout_name(p.layout->kind()));
  (*j)["width"] = p.width();
  (*j)["height"] = p.height();
  (*j)["nits_per_unit"] = round_sig6(p.nits_per_unit());
  (*j)["nits_rule"] = p.nits.rule;
  (*j)["luminance_weights_source"] = p.weights_source;
  (*j)["orientation_deg"] = p.orientation_deg;
}

std::string probe_heading(const Probe& p) {
  return p.path + " (" + std::string(layout_name(p.layout->kind())) + " " + std::to_string(p.width()) + "x" +
         std::to_string(p.height()) + ", " + format_sig(p.nits_per_unit(), 6) + " cd/m² per unit: " + p.nits.rule;
}

}  // namespace probe
