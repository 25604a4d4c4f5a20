#!/bin/sh
# Feeds every case of sun_cases.tsv (the vendored reference table: NREL SPA via pvlib, with its
# own ΔT and UT1 − UTC per row) through probe-sunpos, apparent and --true, and prints the largest
# great-circle separation from the SPA columns: "true MAX apparent MAX" (degrees; apparent only
# where the sun is above 5°, as the required accuracy says), then "ok" when they are within 0.0003°
# (true, the SPA's stated accuracy) and 0.001° (apparent).
# Usage: sunpos_cases.sh TABLE
set -eu
table=$1
grep -v '^#' "$table" | tail -n +2 | while IFS="$(printf '\t')" read -r t lat lon el p tc dt du rest; do
  set -- $(printf '%s\n' "$rest" | tr '\t' ' ')
  line="${t}Z $lat $lon $el $p $tc"
  app=$(echo "$line" | probe-sunpos -p 9 --delta-t "$dt" --dut1 "$du")
  tru=$(echo "$line" | probe-sunpos -p 9 --true --delta-t "$dt" --dut1 "$du")
  # $1 tai_utc, $2 dut1 source, $3..$6 SPA apparent zenith/azimuth, true zenith/azimuth
  echo "$app $tru $3 $4 $5 $6"
done | awk '
  function sep(z1, a1, z2, a2,   e1, e2, c, r) {
    r = 3.14159265358979 / 180
    e1 = (90 - z1) * r
    e2 = (90 - z2) * r
    c = sin(e1) * sin(e2) + cos(e1) * cos(e2) * cos((a1 - a2) * r)
    if (c > 1) c = 1
    return atan2(sqrt(1 - c * c), c) / r
  }
  NF != 8 { bad++ }
  NF == 8 {
    n++
    s = sep($3, $4, $7, $8)
    if (s > mt) mt = s
    if (90 - $5 > 5) { s = sep($1, $2, $5, $6); if (s > ma) ma = s }
  }
  END {
    printf "%d cases, %d bad, true %.7f apparent %.7f\n", n, bad, mt, ma
    if (n == 200 && bad == 0 && mt < 0.0003 && ma < 0.001) print "ok"
  }'
