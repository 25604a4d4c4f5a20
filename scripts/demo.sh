#!/bin/sh
# Builds (installing dependencies if needed) and runs the main job on the bundled sample probe,
# writing into ./demo-out: the probe converted to a cube cross and back, and a preview; then
# reports the range and illuminance of the sample and of its round trip.
set -eu
cd "$(dirname "$0")/.."
./scripts/build.sh >/dev/null
bin=${PROBE_BUILD_DIR:-build}/apps
sample=examples/probes/rooitou_park_1k.hdr
mkdir -p demo-out
"$bin/probe-convert" "$sample" --to cube-vcross -o demo-out/cross.exr
"$bin/probe-convert" demo-out/cross.exr --to latlong --width 1024 -o demo-out/latlong.exr
"$bin/probe-convert" "$sample" --preview-auto-exposure -o demo-out/preview.png
"$bin/probe-range" "$sample" demo-out/latlong.exr
echo "demo outputs in demo-out/"
