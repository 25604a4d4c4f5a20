// USD layer (.usda): the map as a UsdLux DomeLight, each light as a DistantLight, in absolute
// units (cd/m² and lux), as UsdLux defines them.
//
// Why these conventions (UsdLux schema documentation: DomeLight, DistantLight, LightAPI):
// - The stage is +Y up (upAxis = "Y"), right-handed like ours.
// - DomeLight with texture:format "latlong" follows OpenEXR's latitude-longitude map: longitude
//   0 (the image's centre column) along +Z, longitude +π/2 along +X, which is our frame turned
//   a half turn about +Y. So the dome gets xformOp:rotateXYZ = (0, 180, 0).
// - LightAPI: intensity 1 at exposure 0 is a luminance of 1 nit; the dome's texture multiplies
//   it. inputs:intensity = nits per unit makes each pixel its luminance in cd/m².
// - DistantLight: emits along its local −Z; with inputs:normalize = true its intensity is the
//   illuminance in lux on a surface facing it; inputs:angle is the angular diameter in degrees.
//   Its colour is our rgb_irradiance's tint (largest channel 1).
#include "export/export_internal.h"

namespace probe {

using namespace export_detail;

ExportText write_usd(const ExportScene& scene) {
  require_layout(scene, ExportTarget::kUsd);
  std::string t = "#usda 1.0\n(\n    doc = \"\"\"";
  t += provenance(scene, "USD");
  t += "units: absolute (DomeLight intensity = nits per unit, so a pixel is its luminance in cd/m2; "
       "DistantLight intensity in lux, normalized)\n";
  t += "transform: the dome turned 180 deg about +Y (OpenEXR lat-long: centre column along +Z)\"\"\"\n";
  t += "    metersPerUnit = 1\n    upAxis = \"Y\"\n    defaultPrim = \"ProbeRig\"\n)\n\n";
  t += "def Xform \"ProbeRig\"\n{\n";
  t += "    def DomeLight \"Sky\"\n    {\n";
  t += "        float inputs:exposure = 0\n";
  t += "        float inputs:intensity = " + num(scene.nits_per_unit) + "\n";
  t += "        asset inputs:texture:file = @" + scene.map_path + "@\n";
  t += "        token inputs:texture:format = \"latlong\"\n";
  t += "        float3 xformOp:rotateXYZ = (0, 180, 0)\n";
  t += "        uniform token[] xformOpOrder = [\"xformOp:rotateXYZ\"]\n    }\n";
  int k = 0;
  for (const ExportLight& l : scene.lights) {
    double scale = 0.0;
    const std::array<double, 3> c = tint(l.rgb_irradiance, &scale);
    const std::array<double, 4> q = quaternion_from_minus_z(-l.direction);
    t += "\n    def DistantLight \"Light" + std::to_string(k++) + "\" (\n        doc = \"" + l.kind +
         "\"\n    )\n    {\n";
    t += "        float inputs:angle = " + num(2.0 * l.angular_radius_deg) + "\n";
    t += "        color3f inputs:color = (" + num(c[0]) + ", " + num(c[1]) + ", " + num(c[2]) + ")\n";
    t += "        float inputs:exposure = 0\n";
    t += "        float inputs:intensity = " + num(l.illuminance_lux) + "\n";
    t += "        bool inputs:normalize = 1\n";
    t += "        quatf xformOp:orient = (" + num(q[0]) + ", " + num(q[1]) + ", " + num(q[2]) + ", " +
         num(q[3]) + ")\n";
    t += "        uniform token[] xformOpOrder = [\"xformOp:orient\"]\n    }\n";
  }
  t += "}\n";
  ExportText out;
  out.text = std::move(t);
  out.assumed["frame"] = "USD stage (upAxis Y, right-handed) = probe-tools world";
  out.assumed["environment_transform"] = "DomeLight rotateXYZ (0, 180, 0)";
  out.assumed["units"] = "absolute: DomeLight intensity = nits per unit (cd/m2), DistantLight lux";
  out.assumed["lights"] = scene.lights.size();
  return out;
}

}  // namespace probe
