#!/bin/sh
# sun_at.sh EXTRACT.json AZ EL TOL: the sun of a probe-sun-extract --json line lies within TOL
# degrees of the direction (map azimuth AZ, elevation EL, degrees; docs/conventions.md). With AZ =
# "peak" and EL a probe-range --json file of a lat-long map, the direction is that map's brightest
# pixel centre. Prints both directions and the angle; fails without a light of kind sun.
sun=$(sed -n 's/.*"kind":"sun","azimuth_deg":\([-0-9.e+]*\),"elevation_deg":\([-0-9.e+]*\).*/\1 \2/p' "$1")
if [ -z "$sun" ]; then echo "no sun in $1"; exit 1; fi
if [ "$2" = peak ]; then
  size=$(sed -n 's/^{[^{}]*"width":\([0-9]*\),"height":\([0-9]*\).*/\1 \2/p' "$3")
  pix=$(sed -n 's/.*"peak_pixel":\[\([0-9]*\),\([0-9]*\)\].*/\1 \2/p' "$3")
  set -- "$1" $(echo $size $pix | awk '{print 360 * (($3 + 0.5) / $1 - 0.5), 90 - 180 * ($4 + 0.5) / $2}') "$4"
fi
echo "sun $sun, expected $2 $3"
echo $sun "$2" "$3" "$4" | awk '{
  r = atan2(0, -1) / 180
  c = sin($2 * r) * sin($4 * r) + cos($2 * r) * cos($4 * r) * cos(($1 - $3) * r)
  if (c > 1) c = 1
  d = atan2(sqrt(1 - c * c), c) / r
  print "angle", d, "tolerance", $5
  exit !(d < $5) }'
