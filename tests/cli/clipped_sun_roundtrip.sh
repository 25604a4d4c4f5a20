#!/bin/sh
# clipped_sun_roundtrip.sh TOOLS TYPE LAT LON UTC UNDER CLIP "DEFECTS"
# A clear sky (CIE type TYPE) whose sun, at the place and instant, was captured UNDER times
# under-exposed and then clipped at CLIP times the circumsolar sky (the brightest sky pixel of the
# same sky rendered without its sun), as a camera does; DEFECTS adds occluders (probe-sky
# --buildings-deg, --trees). Then probe-sun-extract, probe-compensate (IES clear-sky ratio) and
# probe-reconstruct --lat --lon --time. Checks, printing every number: the sun is found and
# saturated, its direction within its source's angular radius of the truth, and compensation and
# reconstruction give back the truth's direct normal illuminance within 3 % (reconstruction
# always; compensation when no sky is hidden, since it scales to the sky it sees). Exit 1 on any
# failure.
set -e
T=$1 TYPE=$2 LAT=$3 LON=$4 UTC=$5 UNDER=$6 CLIP=$7 DEFECTS=$8
num() { sed -n "s/.*\"$1\":\([-0-9.e+]*\).*/\1/p"; }
pos=$(echo "$UTC $LAT $LON" | "$T/probe-sunpos" --json)
el=$(echo "$pos" | num elevation_deg)
az=$(echo "$pos" | num azimuth_deg)
doy=$(date -u -d "$UTC" +%j | sed 's/^0*//')
sky="--model cie:$TYPE --width 1024 --sun-elevation $el --sun-azimuth $az --day-of-year $doy"
# shellcheck disable=SC2086
"$T/probe-sky" -q $sky --no-sun --float -o nosun.exr > /dev/null
csky=$("$T/probe-range" --json nosun.exr | sed -n 's/.*"sky":{[^}]*"max_cd_m2":\([-0-9.e+]*\).*/\1/p')
clip=$(awk -v l="$csky" -v c="$CLIP" 'BEGIN { printf "%.6g", c * l / 179 }')
# shellcheck disable=SC2086
"$T/probe-sky" -q $sky --sun-scale "$(awk -v u="$UNDER" 'BEGIN { print 1 / u }')" --clip "$clip" $DEFECTS \
  -o sky.exr --truth truth.json > /dev/null
"$T/probe-sun-extract" -q sky.exr -o cut.exr --lights-out cut.json --json > ex.json
"$T/probe-compensate" -q cut.exr --lights cut.json --day-of-year "$doy" --lights-out comp.json --json > comp.out
"$T/probe-reconstruct" -q cut.exr --lights cut.json --lat "$LAT" --lon "$LON" --time "$UTC" --json \
  --lights-out abs.json > rec.json
e_true=$(tr -d '\n ' < truth.json | num sun_direct_normal_lux)
sunl=$(tr -d '\n ' < cut.json | sed -n 's/.*{\("type":"directional","kind":"sun"[^}]*\)}.*/\1/p')
[ -n "$sunl" ] || { echo "no sun extracted (clip $clip, circumsolar sky $csky cd/m2)"; exit 1; }
echo "$sunl" | grep -q '"saturated":true' || { echo "the sun is not saturated: $sunl"; exit 1; }
e_comp=$(tr -d '\n ' < comp.json | sed -n 's/.*{\("type":"directional","kind":"sun"[^}]*\)}.*/\1/p' | num illuminance_lux)
e_rec=$(sed -n 's/.*"sun_illuminance_lux":{\([^}]*\)}.*/{\1}/p' rec.json | num reconstructed)
awk -v az="$(echo "$sunl" | num azimuth_deg)" -v el="$(echo "$sunl" | num elevation_deg)" \
    -v rad="$(echo "$sunl" | num angular_radius_deg)" -v azt="$az" -v elt="$el" -v et="$e_true" \
    -v ec="$e_comp" -v er="$e_rec" -v hidden="$DEFECTS" -v clip="$clip" -v cs="$csky" 'BEGIN {
  pi = atan2(0, -1); r = pi / 180
  # map azimuth = compass azimuth at orientation 0
  a1 = az * r; e1 = el * r; a2 = azt * r; e2 = elt * r
  x = sin(a1) * cos(e1) - sin(a2) * cos(e2); y = sin(e1) - sin(e2); z = cos(a1) * cos(e1) - cos(a2) * cos(e2)
  ang = 2 * atan2(sqrt(x * x + y * y + z * z) / 2, sqrt(1 - (x * x + y * y + z * z) / 4)) / r
  dc = (ec - et) / et; dr = (er - et) / et; if (dc < 0) dc = -dc; if (dr < 0) dr = -dr
  printf "sun at %.3g deg: clip %g (circumsolar sky %g cd/m2), direction %.3g deg (radius %.3g), compensated %g lx (%.3g %%), reconstructed %g lx (%.3g %%) of %g\n", elt, clip, cs, ang, rad, ec, 100 * dc, er, 100 * dr, et
  ok = ang <= rad && dr < 0.03 && (hidden != "" || dc < 0.03)
  print ok ? "round trip ok" : "round trip FAILED"
  exit !ok }'
