// Private to libprobe's export layer: what every writer shares.
#pragma once

#include "probe/export/writers.h"
#include "probe/core/math.h"

#include <array>
#include <string>

namespace probe::export_detail {

// Shortest text that reads back as the same double.
std::string num(double v);
// Unit quaternion (w, x, y, z) turning (0, 0, −1) onto the unit vector to: the orientation of a
// light that, like most renderers' directional lights, shines along its local −Z.
std::array<double, 4> quaternion_from_minus_z(const Vec3& to);
// rgb / max(rgb) (a tint with its largest channel 1) and max(rgb); (1, 1, 1) and 0 for black.
std::array<double, 3> tint(const std::array<double, 3>& rgb, double* scale);
// The lines every scene states (without comment markers): source map, photometric scale, frame.
std::string provenance(const ExportScene& scene, const std::string& target);
// UsageError unless scene.layout is the target's map layout.
void require_layout(const ExportScene& scene, ExportTarget target);

}  // namespace probe::export_detail
