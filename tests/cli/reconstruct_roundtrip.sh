#!/bin/sh
# reconstruct_roundtrip.sh TOOLS LAT LON UTC ORIENTATION EXPECT_K "SKY_ARGS" "RECONSTRUCT_ARGS" ["EXTRACT_ARGS"]
# A probe-reconstruct round trip with known truth: the sun's position for the place and instant
# (probe-sunpos, NREL SPA), a probe-sky sky with that sun seen from ORIENTATION (SKY_ARGS: model,
# defects), probe-sun-extract, then probe-reconstruct --lat --lon RECONSTRUCT_ARGS (which give the
# time or the date). Checks, printing every number: the sun's direct normal illuminance within 3 %
# of the truth, the recovered nits per unit within 3 % of EXPECT_K (the sky scale: 179, or 179/2^EV
# for an exposure defect), the reconstructed sun's direction within 0.1° of the truth, the time
# within 2 minutes and the orientation within 0.2°. EXTRACT_ARGS: probe-sun-extract's options
# (--max-lights 0: no sun extracted, placed by the solar position). Exit 1 on any failure.
set -e
T=$1 LAT=$2 LON=$3 UTC=$4 OR=$5 EXPECT_K=$6 SKY_ARGS=$7 R_ARGS=$8 X_ARGS=${9:-}
num() { sed -n "s/.*\"$1\":\([-0-9.e+]*\).*/\1/p"; }
pos=$(echo "$UTC $LAT $LON" | "$T/probe-sunpos" --json)
el=$(echo "$pos" | num elevation_deg)
az=$(echo "$pos" | num azimuth_deg)
doy=$(date -u -d "$UTC" +%j | sed 's/^0*//')
# shellcheck disable=SC2086
"$T/probe-sky" -o sky.exr --truth truth.json --width 1024 --sun-elevation "$el" --sun-azimuth "$az" \
  --orientation "$OR" --day-of-year "$doy" $SKY_ARGS > /dev/null
# shellcheck disable=SC2086
"$T/probe-sun-extract" -q $X_ARGS sky.exr -o cut.exr --lights-out cut.json > /dev/null
# shellcheck disable=SC2086
"$T/probe-reconstruct" cut.exr --lights cut.json --lat "$LAT" --lon "$LON" $R_ARGS --json \
  -o abs.exr --lights-out abs.json > rec.json
e_true=$(tr -d '\n ' < truth.json | num sun_direct_normal_lux)
sun=$(sed -n 's/.*"sun_illuminance_lux":{\([^}]*\)}.*/\1/p' rec.json)
e_rec=$(echo "{$sun}" | num reconstructed)
k_rec=$(sed -n 's/.*"sky":{.*"nits_per_unit":\([-0-9.e+]*\),"sky_scale".*/\1/p' rec.json)
sunj=$(sed -n 's/.*"sun":{\([^}]*\)}.*/\1/p' rec.json)
el_rec=$(echo "{$sunj}" | num elevation_deg)
az_rec=$(echo "{$sunj}" | num map_azimuth_deg)
or_rec=$(num orientation_deg < rec.json | head -1)
t_rec=$(sed -n 's/.*"time":{"utc":"\([^"]*\)".*/\1/p' rec.json)
awk -v e="$e_rec" -v et="$e_true" -v k="$k_rec" -v kt="$EXPECT_K" -v el="$el_rec" -v az="$az_rec" \
    -v elt="$el" -v azt="$az" -v o="$OR" -v orr="$or_rec" \
    -v dt="$(( $(date -u -d "$t_rec" +%s) - $(date -u -d "$UTC" +%s) ))" 'BEGIN {
  pi = atan2(0, -1); r = pi / 180
  a1 = az * r; e1 = el * r; a2 = (azt - o) * r; e2 = elt * r
  x = sin(a1) * cos(e1) - sin(a2) * cos(e2); y = sin(e1) - sin(e2); z = cos(a1) * cos(e1) - cos(a2) * cos(e2)
  ang = 2 * atan2(sqrt(x * x + y * y + z * z) / 2, sqrt(1 - (x * x + y * y + z * z) / 4)) / r
  de = (e - et) / et; dk = (k - kt) / kt; dor = orr - o
  dor = dor - 360 * int(dor / 360); if (dor > 180) dor -= 360; if (dor < -180) dor += 360
  if (de < 0) de = -de; if (dk < 0) dk = -dk; if (dor < 0) dor = -dor; if (dt < 0) dt = -dt
  printf "sun %g lx (truth %g, %.3g %%), nits per unit %g (expected %g, %.3g %%), direction %.4g deg, time %d s, orientation %.4g deg\n", e, et, 100 * de, k, kt, 100 * dk, ang, dt, dor
  ok = de < 0.03 && dk < 0.03 && ang < 0.1 && dt <= 120 && dor < 0.2
  print ok ? "round trip ok" : "round trip FAILED"
  exit !ok }'
