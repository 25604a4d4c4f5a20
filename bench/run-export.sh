#!/bin/sh
# probe-export's scenes rendered by the real renderers next to probe-render-sphere (bench, not a
# test): (a) a probe-sky clear sky with its sun extracted, (b) the bundled sample probe. Prints,
# for each renderer, the ratio of means per channel, the 8x8-block luminance difference, and
# which side of the sphere the shadow falls on in each image.
#   bench/run-export.sh [BUILD_DIR]     (default build; renderers from scripts/install-bench-deps.sh
#                                        and Debian's blender, each skipped when absent)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../build}" && pwd)
venv="${PROBE_BENCH_VENV:-$HOME/.cache/probe-tools/bench-venv}"
export PATH="$build/apps:$PATH"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
W=${W:-128} H=${H:-128} SPP=${SPP:-256}
cd "$dir"
probe-sky --sun-elevation 35 --sun-azimuth 60 --width 1024 -o clear.exr -q
probe-sun-extract -q clear.exr -o a.exr > /dev/null
probe-sun-extract -q "$here/../examples/probes/rooitou_park_1k.hdr" -o b.exr > /dev/null
# The shadow's side: the ground's row band below the sphere, mean of the left third against the
# right third ("left" when the left is darker).
side() {
  "$venv/bin/python" - "$1" <<'PY'
import sys
import numpy as np
import mitsuba as mi
mi.set_variant("scalar_rgb")
a = np.array(mi.Bitmap(sys.argv[1]).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False))
h, w = a.shape[:2]
y = a[int(0.80 * h):int(0.95 * h)] @ np.array([0.2126, 0.7152, 0.0722])
left, right = y[:, : w // 3].mean(), y[:, 2 * w // 3:].mean()
print("left" if left < right else "right", round(float(min(left, right) / max(left, right)), 3))
PY
}
for p in a b; do
  probe-render-sphere -q $p.exr --width $W --height $H --spp $SPP -o ref-$p.exr
  echo "== probe $p ($( [ $p = a ] && echo 'probe-sky clear sky, sun extracted' || echo 'bundled sample, sun extracted')): reference shadow $(side ref-$p.exr)"
  if [ -x "$venv/bin/mitsuba" ]; then
    probe-export -q $p.exr --target mitsuba -o rig-$p.xml
    "$venv/bin/python" "$here/render/export_scenes.py" mitsuba rig-$p.xml scene-$p.xml \
      --width $W --height $H --spp $SPP --max-depth 5
    "$venv/bin/mitsuba" -m scalar_rgb -o mitsuba-$p.exr scene-$p.xml > /dev/null
    echo "mitsuba: $("$venv/bin/python" "$here/render/compare.py" agree mitsuba-$p.exr ref-$p.exr |
      "$venv/bin/python" -c 'import json,sys; j=json.load(sys.stdin); print("ratio of means", j["ratio_of_means_rgb"], "block8 luminance", j["block8"])')"
    echo "mitsuba shadow: $(side mitsuba-$p.exr)"
  else
    echo "mitsuba: skipped (scripts/install-bench-deps.sh)"
  fi
  if command -v blender > /dev/null; then
    probe-export -q $p.exr --target blender -o rig-$p.py
    blender -b --factory-startup -P "$here/render/export_scenes.py" -- blender rig-$p.py "$dir/blender-$p.exr" \
      --width $W --height $H --spp $SPP --max-depth 5 > blender-$p.log 2>&1 || { tail -20 blender-$p.log; exit 1; }
    echo "blender: $("$venv/bin/python" "$here/render/compare.py" agree blender-$p.exr ref-$p.exr |
      "$venv/bin/python" -c 'import json,sys; j=json.load(sys.stdin); print("ratio of means", j["ratio_of_means_rgb"], "block8 luminance", j["block8"])')"
    echo "blender shadow: $(side blender-$p.exr)"
  else
    echo "blender: skipped (apt-get install blender)"
  fi
done
