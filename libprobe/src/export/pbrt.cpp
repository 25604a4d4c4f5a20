// pbrt-v4 scene fragment (for `Include` inside the world block): the map as an "infinite" light
// (pbrt-v4 reads equal-area octahedral squares only), each light as a "distant" light, in the
// map's units.
//
// Why these conventions (pbrt-v4 User's Guide and file format, "Lights"; Physically Based
// Rendering 4th ed. §3.8.3 and §12.5):
// - Our world coordinates are written into pbrt's as they are. pbrt's coordinate system is
//   left-handed, so its camera shows any scene given in our right-handed coordinates mirrored,
//   environment and geometry alike; the lighting is unchanged.
// - The infinite light looks a direction up at EqualAreaSphereToSquare(renderFromLight⁻¹ w).
//   Our equal-area layout (layout.h) puts pbrt's map frame (x', y', z') at our (Z, X, Y), so
//   renderFromLight is that rotation: −120° about (1, 1, 1), `Rotate -120 1 1 1`.
// - pbrt-v4 divides an RGB light's scale by the photometric value of the colour space's
//   illuminant, for the image's pixels and for a distant light's L alike, so keeping both in the
//   map's units (scale 1; L = our rgb_irradiance, the irradiance on a surface facing the light)
//   keeps their ratio. A distant light's "from" − "to" points towards the light.
#include "export/export_internal.h"
#include "probe/core/number_format.h"

namespace probe {

using namespace export_detail;

ExportText write_pbrt(const ExportScene& scene) {
  require_layout(scene, ExportTarget::kPbrt);
  std::string t;
  std::string p = provenance(scene, "pbrt-v4");
  p += "units: the map's (infinite scale 1; distant L = irradiance in map units x sr, scale 1)\n";
  p += "transform: renderFromLight = Rotate -120 1 1 1 (pbrt's equal-area frame (x', y', z') "
       "onto probe-tools (Z, X, Y)); include inside WorldBegin\n";
  for (std::size_t a = 0, b; a < p.size(); a = b + 1) {
    b = p.find('\n', a);
    t += "# " + p.substr(a, b - a) + "\n";
  }
  t += "AttributeBegin\n";
  t += "    Rotate -120 1 1 1\n";
  t += "    LightSource \"infinite\"\n";
  t += "        \"string filename\" \"" + scene.map_path + "\"\n";
  t += "        \"float scale\" 1\n";
  t += "AttributeEnd\n";
  for (const ExportLight& l : scene.lights) {
    t += "# " + l.kind + ": " + format_sig(l.illuminance_lux, 6) + " lx at normal incidence, angular radius " +
         format_sig(l.angular_radius_deg, 4) + " deg (a delta light in pbrt)\n";
    t += "LightSource \"distant\"\n";
    t += "    \"point3 from\" [ " + num(l.direction.x) + " " + num(l.direction.y) + " " +
         num(l.direction.z) + " ]\n";
    t += "    \"point3 to\" [ 0 0 0 ]\n";
    t += "    \"rgb L\" [ " + num(l.rgb_irradiance[0]) + " " + num(l.rgb_irradiance[1]) + " " +
         num(l.rgb_irradiance[2]) + " ]\n";
    t += "    \"float scale\" 1\n";
  }
  ExportText out;
  out.text = std::move(t);
  out.assumed["frame"] = "pbrt world coordinates = probe-tools world coordinates (pbrt is left-handed)";
  out.assumed["environment_transform"] = "Rotate -120 1 1 1";
  out.assumed["units"] = "map units (infinite scale 1; distant L in map units x sr)";
  out.assumed["lights"] = scene.lights.size();
  return out;
}

}  // namespace probe
