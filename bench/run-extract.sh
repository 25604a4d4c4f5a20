#!/bin/sh
# Benchmark of probe-sun-extract against probe-range on the same file, side by side,
# and oiiotool --stats as the outside peer. Not a test: run by hand on a quiet machine,
#   bench/run-extract.sh [BUILD_DIR] [SIZES]
# and copy the table into bench/README.md. Inputs go to $BENCH_DIR (default /tmp/probe-bench).
# The extraction writes its cut probe and lights next to the inputs: an EXR input is patched
# (only the chunks holding cut pixels re-encoded), an .hdr input is written as a new ZIP EXR.
set -eu
build=${1:-build}
sizes=${2:-"2048 8192 16384"}
dir=${BENCH_DIR:-/tmp/probe-bench}
mkdir -p "$dir"
. "$(dirname "$0")/common.sh"
printf 'size\tformat\tfloat_MB\toiiotool_s\trange_s\trange_MB\trange_nosources_s\textract_s\textract_MB\textract_vs_range\textract_mem_vs_float\n'
for w in $sizes; do
  for fmt in zip hdr; do
    ext=exr; [ "$fmt" = hdr ] && ext=hdr
    f="$dir/sky_${w}_${fmt}.${ext}"
    [ -f "$f" ] || "$build/bench/make_probe" "$w" "$fmt" "$f"
    cat "$f" > /dev/null  # warm cache
    float_mb=$(( w * w / 2 * 12 / 1048576 ))
    set -- $(best oiiotool --stats "$f"); o_s=$1
    set -- $(best "$build/apps/probe-range" -q "$f"); r_s=$1; r_m=$2
    set -- $(best "$build/apps/probe-range" -q --no-sources "$f"); n_s=$1
    set -- $(best "$build/apps/probe-sun-extract" -q "$f" -o "$dir/cut_${w}_${fmt}.exr" --lights-out "$dir/l_${w}_${fmt}.json"); e_s=$1; e_m=$2
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "${w}x$((w / 2))" "$fmt" "$float_mb" "$o_s" "$r_s" "$r_m" "$n_s" \
      "$e_s" "$e_m" "$(awk -v a="$e_s" -v b="$r_s" 'BEGIN{printf "%.2f", a / b}')" \
      "$(awk -v a="$e_m" -v b="$float_mb" 'BEGIN{printf "%.2f", a / b}')"
  done
done
