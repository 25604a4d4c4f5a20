// Mitsuba 3 scene fragment (an includable <scene>): the map as an envmap, each light as a
// directional emitter, all in the map's units.
//
// Why these conventions (Mitsuba 3 plugin reference, "Environment emitter (envmap)" and
// "Distant directional emitter (directional)"; its envmap.cpp, which looks a local direction v up
// at u = atan2(v.x, −v.z)/2π, v = acos(v.y)/π):
// - Mitsuba's world is right-handed and +Y up like ours. Its envmap shows the image's centre
//   column (u = ½) along local +Z and u = ¾ along +X; ours shows them along −Z and +X. So
//   to_world is a half turn about +Y, which takes Mitsuba's local frame onto ours.
// - envmap: radiance = pixel value × scale, so scale 1 keeps the map's units.
// - directional: `direction` is the direction the light travels (away from the source), our −d;
//   `irradiance` is the irradiance on a surface facing it, in the same units as the envmap's
//   radiance × sr: our rgb_irradiance. Mitsuba's directional light is a delta light; the sun's
//   angular size has no parameter there, and is stated in a comment.
#include "export/export_internal.h"
#include "probe/core/number_format.h"

namespace probe {

using namespace export_detail;

ExportText write_mitsuba(const ExportScene& scene) {
  require_layout(scene, ExportTarget::kMitsuba);
  std::string t;
  t += "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!--\n";
  t += provenance(scene, "Mitsuba 3");
  t += "units: the map's (envmap scale 1; directional irradiance = map units x sr); multiply both "
       "by the nits per unit for cd/m2 and lux\n";
  t += "to_world: a half turn about +Y (Mitsuba's envmap centre column looks along +Z, ours along "
       "-Z)\n-->\n";
  t += "<scene version=\"3.0.0\">\n";
  t += "    <emitter type=\"envmap\" id=\"probe_sky\">\n";
  t += "        <string name=\"filename\" value=\"" + scene.map_path + "\"/>\n";
  t += "        <float name=\"scale\" value=\"1\"/>\n";
  t += "        <transform name=\"to_world\">\n";
  t += "            <rotate y=\"1\" angle=\"180\"/>\n";
  t += "        </transform>\n";
  t += "    </emitter>\n";
  int k = 0;
  for (const ExportLight& l : scene.lights) {
    const Vec3 travel = -l.direction;
    t += "    <!-- " + l.kind + ": " + format_sig(l.illuminance_lux, 6) + " lx at normal incidence, angular "
         "radius " + format_sig(l.angular_radius_deg, 4) + " deg (a delta light in Mitsuba) -->\n";
    t += "    <emitter type=\"directional\" id=\"probe_light_" + std::to_string(k++) + "\">\n";
    t += "        <vector name=\"direction\" x=\"" + num(travel.x) + "\" y=\"" + num(travel.y) +
         "\" z=\"" + num(travel.z) + "\"/>\n";
    t += "        <rgb name=\"irradiance\" value=\"" + num(l.rgb_irradiance[0]) + ", " +
         num(l.rgb_irradiance[1]) + ", " + num(l.rgb_irradiance[2]) + "\"/>\n";
    t += "    </emitter>\n";
  }
  t += "</scene>\n";
  ExportText out;
  out.text = std::move(t);
  out.assumed["frame"] = "Mitsuba world = probe-tools world (both right-handed, +Y up)";
  out.assumed["environment_transform"] = "rotate y 180 deg";
  out.assumed["units"] = "map units (envmap scale 1, irradiance in map units x sr)";
  out.assumed["lights"] = scene.lights.size();
  return out;
}

}  // namespace probe
