#!/bin/sh
# Benchmark of probe-sun-extract's source rule: the compact rule (default) against the paper's
# (--all-sources) on real probes — how many lights each makes, and the render noise of
# probe-render-sphere at equal samples and at equal time against a converged render of the
# original probe (its sources left in the map, sampled apart). Not a test: run by hand,
#   bench/run-sources.sh [BUILD_DIR]
# Env: PROBES ("st_fagans_interior_1k.hdr empty_warehouse_01_1k.hdr ..." in $PROBES_DIR, default
# /work/shared/probes), SIZE (128: the render's width and height), SPP (16), REF_SPP (1024),
# BENCH_DIR (/tmp/probe-bench-sources). Prints one row a probe and rule: lights, seconds,
# RMSE (idiff's RMS error) against the reference, and RMSE scaled to equal time
# (RMSE × sqrt(seconds / the compact rule's seconds), Monte Carlo noise falling as 1/sqrt(time)).
set -eu
build=$(cd "${1:-build}" && pwd)
probes_dir=${PROBES_DIR:-/work/shared/probes}
probes=${PROBES:-"st_fagans_interior_1k.hdr empty_warehouse_01_1k.hdr studio_small_03_1k.hdr openexr-images_StageEnvLatLong.exr lebombo_1k.hdr forest_slope_1k.hdr"}
size=${SIZE:-128} spp=${SPP:-16} ref_spp=${REF_SPP:-1024}
dir=${BENCH_DIR:-/tmp/probe-bench-sources}
mkdir -p "$dir"
x="$build/apps/probe-sun-extract" r="$build/apps/probe-render-sphere"
now() { date +%s.%N; }
echo "probe rule lights seconds rmse rmse_equal_time"
for p in $probes; do
  n=${p%.*}
  in="$probes_dir/$p"
  ref="$dir/$n.ref.exr"
  [ -f "$ref" ] || "$r" -q "$in" --no-lights --width "$size" --height "$size" --spp "$ref_spp" -o "$ref"
  t_compact=
  for rule in compact all; do
    flag=; [ "$rule" = all ] && flag=--all-sources
    # shellcheck disable=SC2086
    "$x" -q $flag "$in" -o "$dir/$n.$rule.cut.exr" --lights-out "$dir/$n.$rule.json" > /dev/null
    lights=$(jq '.lights | length' "$dir/$n.$rule.json")
    t0=$(now)
    "$r" -q "$dir/$n.$rule.cut.exr" --lights "$dir/$n.$rule.json" --width "$size" --height "$size" --spp "$spp" \
      -o "$dir/$n.$rule.exr"
    t1=$(now)
    secs=$(echo "$t1 - $t0" | bc -l)
    [ -n "$t_compact" ] || t_compact=$secs
    rmse=$(idiff -a "$dir/$n.$rule.exr" "$ref" 2>&1 | sed -n 's/.*RMS error = \([0-9.e+-]*\).*/\1/p' | head -1)
    eq=$(echo "$rmse * sqrt($secs / $t_compact)" | bc -l)
    printf '%s %s %s %.3f %s %.4g\n' "$n" "$rule" "$lights" "$secs" "$rmse" "$eq"
  done
done
