#!/bin/sh
# probe-export's scenes read by the real consumers: Mitsuba 3 and usd-core (Python, from the venv
# scripts/install-bench-deps.sh makes) and the Khronos glTF validator (npm). Exits 77 (skipped)
# with a message when the consumer is absent: the normal test run never needs them.
#   export_consumers.sh TARGET SAMPLE WORKDIR
# Runs in WORKDIR, made anew (the test's own). The probe: SAMPLE with its sun extracted.
set -eu
target=$1 sample=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
venv="${PROBE_BENCH_VENV:-$HOME/.cache/probe-tools/bench-venv}"
py="$venv/bin/python"
skip() { echo "skipped: $1 (install it with scripts/install-bench-deps.sh)"; exit 77; }
case $target in
  mitsuba) [ -x "$py" ] && "$py" -c "import mitsuba" 2>/dev/null || skip "Mitsuba 3 is not installed" ;;
  usd) [ -x "$py" ] && "$py" -c "import pxr.Usd" 2>/dev/null || skip "usd-core is not installed" ;;
  blender) command -v blender >/dev/null || skip "Blender is not installed (Debian: apt-get install blender)" ;;
  gltf) command -v node >/dev/null && [ -d "$venv/node/node_modules/gltf-validator" ] ||
          skip "the Khronos gltf-validator is not installed" ;;
esac
probe-sun-extract -q "$sample" -o cut.exr --lights-out lights.json > /dev/null
# The direction of the sun, and where our lat-long convention (docs/conventions.md) puts it in the
# original map: x = W(½ + φ/360), y = H(½ − e/180).
sun=$(sed -n 's/.*"direction": *\[\([^]]*\)\].*/\1/p' lights.json | head -1 | tr -d ' ')
[ -n "$sun" ] || { sun=$(tr -d '\n ' < lights.json | sed 's/.*"direction":\[\([^]]*\)\].*/\1/'); }
case $target in
mitsuba)
  # The uncut map with the same lights: the envmap must be bright where the light comes from.
  probe-export "$sample" --lights lights.json --target mitsuba -o rig.xml -q
  "$py" - "$sun" <<'PY'
import sys
import mitsuba as mi
mi.set_variant("scalar_rgb")
d = mi.ScalarVector3f([float(v) for v in sys.argv[1].split(",")])
scene = mi.load_file("rig.xml")
env = [e for e in scene.emitters() if e.is_environment()][0]
sun = [e for e in scene.emitters() if not e.is_environment()][0]
it = mi.Interaction3f()
it.p = mi.ScalarPoint3f(0, 0, 0)
ds, w = sun.sample_direction(it, mi.ScalarPoint2f(0.5, 0.5))
err = max(abs(ds.d[k] - d[k]) for k in range(3))
si = mi.SurfaceInteraction3f()
si.wi = -d
at_sun = env.eval(si)[1]
si.wi = d
opposite = env.eval(si)[1]
print("mitsuba: directional towards", list(ds.d), "error", err, "; envmap at the sun", at_sun,
      "opposite", opposite)
# Why 1e-6: the XML's shortest decimals read back as single floats (scalar_rgb).
assert err < 1e-6, "directional light points elsewhere"
# The sun's pixels are 1e4 times the sky or more: 100 times the opposite side is unmistakable.
assert at_sun > 100 * opposite, "the envmap's bright pixels are not where the light comes from"
PY
  ;;
usd)
  probe-export cut.exr --target usd -o rig.usda -q
  w=$(sed -n 's/.*"width": *\([0-9]*\).*/\1/p' lights.json | head -1)
  h=$(sed -n 's/.*"height": *\([0-9]*\).*/\1/p' lights.json | head -1)
  az=$(sed -n 's/.*"azimuth_deg": *\([-0-9.e+]*\).*/\1/p' lights.json | head -1)
  el=$(sed -n 's/.*"elevation_deg": *\([-0-9.e+]*\).*/\1/p' lights.json | head -1)
  lux=$(sed -n 's/.*"illuminance_lux": *\([-0-9.e+]*\).*/\1/p' lights.json | head -1)
  "$py" - "$sun" "$w" "$h" "$az" "$el" "$lux" <<'PY'
import math, sys
from pxr import Gf, Usd, UsdGeom, UsdLux, UsdValidation
d = Gf.Vec3d(*[float(v) for v in sys.argv[1].split(",")])
W, H, az, el, lux = int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
stage = Usd.Stage.Open("rig.usda")
ctx = UsdValidation.ValidationContext(UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
errors = ctx.Validate(stage)
for e in errors:
    print("validation:", e.GetName(), e.GetMessage())
assert not errors, "UsdValidation reports errors"
assert UsdGeom.GetStageUpAxis(stage) == "Y"
dome = UsdLux.DomeLight(stage.GetPrimAtPath("/ProbeRig/Sky"))
light = UsdLux.DistantLight(stage.GetPrimAtPath("/ProbeRig/Light0"))
assert dome.GetTextureFormatAttr().Get() == "latlong"
assert light.GetNormalizeAttr().Get() is True
assert abs(light.GetIntensityAttr().Get() - lux) <= 1e-6 * lux, "intensity is not the illuminance in lux"
# The DistantLight emits along its local -Z: towards the light is +Z in world space.
to_light = UsdGeom.Xformable(light.GetPrim()).ComputeLocalToWorldTransform(0).TransformDir(Gf.Vec3d(0, 0, 1))
# Where the dome shows that direction: world -> dome local, then OpenEXR's lat-long (longitude
# 0 along +Z, +pi/2 along +X; x from +pi at the left edge; latitude +pi/2 at the top).
local = UsdGeom.Xformable(dome.GetPrim()).ComputeLocalToWorldTransform(0).GetInverse().TransformDir(to_light)
lon = math.atan2(local[0], local[2])
lat = math.asin(max(-1.0, min(1.0, local[1] / local.GetLength())))
x, y = W * (math.pi - lon) / (2 * math.pi), H * (0.5 - lat / math.pi)
# The pixel of the sun by our convention.
xs, ys = W * (0.5 + az / 360.0), H * (0.5 - el / 180.0)
print("usd: DistantLight towards", list(to_light), "; dome pixel", (x, y), "; ours", (xs, ys))
assert (to_light - d).GetLength() < 1e-5, "DistantLight points elsewhere"   # float attributes
assert math.hypot(((x - xs + W / 2) % W) - W / 2, y - ys) < 0.01, "the dome shows the sun elsewhere"
PY
  ;;
gltf)
  probe-export cut.exr --target gltf -o rig.gltf -q
  GV="$venv/node/node_modules/gltf-validator" node - rig.gltf <<'JS'
const v = require(process.env.GV);
const fs = require('fs');
const f = process.argv[2];
v.validateBytes(new Uint8Array(fs.readFileSync(f)), {uri: f}).then((r) => {
  console.log('gltf-validator:', JSON.stringify(r.issues));
  process.exit(r.issues.numErrors + r.issues.numWarnings === 0 ? 0 : 1);
}).catch((e) => { console.error(e); process.exit(2); });
JS
  ;;
blender)
  probe-export cut.exr --target blender -o rig.py -q
  w=$(sed -n 's/.*"width": *\([0-9]*\).*/\1/p' lights.json | head -1)
  az=$(sed -n 's/.*"azimuth_deg": *\([-0-9.e+]*\).*/\1/p' lights.json | head -1)
  el=$(sed -n 's/.*"elevation_deg": *\([-0-9.e+]*\).*/\1/p' lights.json | head -1)
  cat > check.py <<'PY'
import math, os, sys
import bpy
from mathutils import Euler, Vector
sun, W, az, el = sys.argv[sys.argv.index("--") + 1:]
d = Vector([float(v) for v in sun.split(",")])
d_b = Vector((d.x, -d.z, d.y))  # Blender (x, y, z) = ours (x, -z, y)
suns = [o for o in bpy.data.objects if o.type == "LIGHT" and o.data.type == "SUN" and o.name.startswith("probe_")]
assert len(suns) == 1, "expected one Sun"
bpy.context.view_layer.update()  # matrix_world follows the rotation only after an update
travel = suns[0].matrix_world.to_3x3() @ Vector((0, 0, -1))
nodes = bpy.context.scene.world.node_tree.nodes
mapping = [n for n in nodes if n.bl_idname == "ShaderNodeMapping"][0]
env = [n for n in nodes if n.bl_idname == "ShaderNodeTexEnvironment"][0]
assert mapping.vector_type == "POINT" and env.projection == "EQUIRECTANGULAR"
# The texture's lookup vector for the direction towards the sun, then Cycles' equirectangular
# mapping (u = 1/2 - atan2(y, x)/2pi, v = 1/2 + elevation/pi from the bottom).
look = Euler(mapping.inputs["Rotation"].default_value, "XYZ").to_matrix() @ d_b
u = 0.5 - math.atan2(look.y, look.x) / (2 * math.pi)
v_top = 0.5 - math.asin(max(-1.0, min(1.0, look.z / look.length))) / math.pi
W = int(W)
x, xs = W * (u % 1.0), W * (0.5 + float(az) / 360.0)
y, ys = W / 2 * v_top, W / 2 * (0.5 - float(el) / 180.0)
print("blender: sun travels", list(travel), "; environment pixel", (x, y), "; ours", (xs, ys))
assert (travel + d_b).length < 1e-5, "the Sun points elsewhere"
assert math.hypot(((x - xs + W / 2) % W) - W / 2, y - ys) < 0.01, "the World shows the sun elsewhere"
PY
  blender -b --factory-startup -P rig.py -P check.py -- "$sun" "$w" "$az" "$el" > blender.log 2>&1 ||
    { cat blender.log; exit 1; }
  grep "^blender:" blender.log
  if grep -q "Error\|Traceback" blender.log; then cat blender.log; exit 1; fi
  ;;
*) echo "unknown target $target" >&2; exit 2 ;;
esac
