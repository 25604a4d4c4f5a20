#!/bin/sh
# rel.sh A B TOL: succeeds when |A − B| / |B| < TOL, printing the three numbers either way.
awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d; print a, b, d; exit !(d < t) }'
