// Blender script (for `blender -b -P scene.py`, optionally `-- --save scene.blend`): the map as
// the World's Environment Texture, each light as a Sun, all in the map's units.
//
// Why these conventions:
// - Blender's world is right-handed and +Z up (Blender Manual, "Scene Layout: Objects,
//   Transform"); ours is +Y up. Blender's (x, y, z) = our (x, −z, y): a quarter turn about +X,
//   so our map's centre column, −Z, is Blender's +Y.
// - Environment Texture, equirectangular (Cycles' direction_to_equirectangular with its default
//   range: u = ½ − atan2(y, x)/2π, v = ½ + elevation/π from the image's bottom): the image's
//   centre column looks along Blender's +X, and u grows towards −Y. A Mapping node of type Point
//   rotates the lookup vector (Blender Manual, "Mapping Node"): a turn of −90° about Z takes
//   Blender's +Y (our centre column) onto +X, where the texture shows the centre column.
// - Background Strength multiplies the texture's value into radiance: 1 keeps the map's units.
// - Sun: shines along its local −Z; Strength is irradiance in W/m² on a surface facing it
//   (Blender Manual, "Light Objects: Sun"), in the same units as the World's radiance × sr, so
//   Strength × Color = our rgb_irradiance; Angle is the sun's angular diameter.
// - Debian 12's Blender 3.4 has no OpenImageDenoise: the script turns denoising off. Cycles
//   clamps indirect samples at 10 by default (Render Properties, Light Paths, Clamping), a bias
//   wherever the map's units make the sunlit ground brighter than that (a 88 klx sun in the
//   default 179 cd/m² units rendered 3 % dark): the script turns clamping off.
#include "export/export_internal.h"

namespace probe {

using namespace export_detail;

namespace {

Vec3 to_blender(const Vec3& d) { return Vec3(d.x, -d.z, d.y); }

std::string py_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

ExportText write_blender(const ExportScene& scene) {
  require_layout(scene, ExportTarget::kBlender);
  std::string t;
  t += "# Blender scene script: blender -b --factory-startup -P THIS.py [-- --save OUT.blend]\n";
  std::string p = provenance(scene, "Blender");
  p += "units: the map's (Background strength 1; Sun strength x colour = irradiance in map units x sr)\n";
  p += "transform: Blender (x, y, z) = probe-tools (x, -z, y); World Mapping: rotation Z -90 deg\n";
  for (std::size_t a = 0, b; a < p.size(); a = b + 1) {
    b = p.find('\n', a);
    t += "# " + p.substr(a, b - a) + "\n";
  }
  t += "import math\nimport os\nimport sys\n\nimport bpy\n\n";
  t += "HERE = os.path.dirname(os.path.abspath(__file__))\n";
  t += "MAP = os.path.join(HERE, " + py_string(scene.map_path) + ")\n";
  t += "# (kind, strength, colour, angle in radians, quaternion w, x, y, z)\nLIGHTS = [\n";
  for (const ExportLight& l : scene.lights) {
    double strength = 0.0;
    const std::array<double, 3> c = tint(l.rgb_irradiance, &strength);
    const std::array<double, 4> q = quaternion_from_minus_z(to_blender(-l.direction));
    t += "    (" + py_string(l.kind) + ", " + num(strength) + ", (" + num(c[0]) + ", " + num(c[1]) +
         ", " + num(c[2]) + "), " + num(2.0 * l.angular_radius_deg * kPi / 180.0) + ", (" +
         num(q[0]) + ", " + num(q[1]) + ", " + num(q[2]) + ", " + num(q[3]) + ")),\n";
  }
  t += "]\n\n";
  t += R"PY(scene = bpy.context.scene
world = scene.world or bpy.data.worlds.new("probe")
scene.world = world
world.use_nodes = True
nodes = world.node_tree.nodes
links = world.node_tree.links
nodes.clear()
coord = nodes.new("ShaderNodeTexCoord")
mapping = nodes.new("ShaderNodeMapping")
mapping.vector_type = "POINT"
mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(-90.0))
env = nodes.new("ShaderNodeTexEnvironment")
env.image = bpy.data.images.load(MAP, check_existing=True)
for name in ("Linear Rec.709", "Linear"):
    try:
        env.image.colorspace_settings.name = name
        break
    except TypeError:
        pass
background = nodes.new("ShaderNodeBackground")
background.inputs["Strength"].default_value = 1.0
output = nodes.new("ShaderNodeOutputWorld")
links.new(coord.outputs["Generated"], mapping.inputs["Vector"])
links.new(mapping.outputs["Vector"], env.inputs["Vector"])
links.new(env.outputs["Color"], background.inputs["Color"])
links.new(background.outputs["Background"], output.inputs["Surface"])

for k, (kind, strength, colour, angle, quat) in enumerate(LIGHTS):
    light = bpy.data.lights.new("probe_%s_%d" % (kind, k), "SUN")
    light.energy = strength
    light.color = colour
    light.angle = angle
    obj = bpy.data.objects.new(light.name, light)
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = quat
    scene.collection.objects.link(obj)

scene.render.engine = "CYCLES"
scene.cycles.use_denoising = False
scene.cycles.sample_clamp_direct = 0.0
scene.cycles.sample_clamp_indirect = 0.0
argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if "--save" in argv:
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(argv[argv.index("--save") + 1]))
)PY";
  ExportText out;
  out.text = std::move(t);
  out.assumed["frame"] = "Blender (x, y, z) = probe-tools (x, -z, y) (Z up)";
  out.assumed["environment_transform"] = "Mapping (Point) rotation Z -90 deg";
  out.assumed["units"] = "map units (Background strength 1; Sun strength in map units x sr)";
  out.assumed["lights"] = scene.lights.size();
  return out;
}

}  // namespace probe
