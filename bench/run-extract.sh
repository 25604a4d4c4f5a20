#!/bin/sh
# Benchmark of probe-sun-extract against probe-range on the same file, side by side,
# and oiiotool --stats as the outside peer. Not a test: run by hand on a quiet machine,
#   bench/run-extract.sh [BUILD_DIR] [SIZES]
# and copy the table into bench/README.md. Inputs go to $BENCH_DIR (default /tmp/probe-bench).
# The extraction writes its cut probe and lights next to the inputs: an EXR input is patched
# (only the chunks holding cut pixels re-encoded), an .hdr input is written as a new ZIP EXR
# (extract_s: the cut map removed before each run, as a first make writes it; replacing_s: over
# the previous run's), same_format_s writes the cut map in the input's format (.hdr: patched, its
# scanlines copied), lights_only_s writes only the lights.
set -eu
build=${1:-build}
sizes=${2:-"2048 8192 16384"}
dir=${BENCH_DIR:-/tmp/probe-bench}
mkdir -p "$dir"
. "$(dirname "$0")/common.sh"
printf 'size\tformat\tfloat_MB\toiiotool_s\trange_s\trange_MB\trange_nosources_s\textract_s\textract_MB\textract_vs_range\textract_mem_vs_float\treplacing_s\treplacing_vs_range\tsame_format_s\tsame_format_vs_range\tlights_only_s\tlights_only_vs_range\n'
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
    cut="$dir/cut_${w}_${fmt}.exr"
    set -- $(FRESH=$cut best "$build/apps/probe-sun-extract" -q "$f" -o "$cut" --lights-out "$dir/l_${w}_${fmt}.json"); e_s=$1; e_m=$2
    set -- $(best "$build/apps/probe-sun-extract" -q "$f" -o "$cut" --lights-out "$dir/l_${w}_${fmt}.json"); r2_s=$1
    # The cut map in the input's own format (patched for both).
    cut_same="$dir/cut_${w}_${fmt}.same.${ext}"
    set -- $(FRESH=$cut_same best "$build/apps/probe-sun-extract" -q "$f" -o "$cut_same" --lights-out "$dir/l_${w}_${fmt}.json"); s_s=$1
    set -- $(best "$build/apps/probe-sun-extract" -q "$f" --lights-out "$dir/l_${w}_${fmt}.json"); l_s=$1
    ratio() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.2f", a / b}'; }
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "${w}x$((w / 2))" "$fmt" "$float_mb" "$o_s" "$r_s" "$r_m" "$n_s" \
      "$e_s" "$e_m" "$(ratio "$e_s" "$r_s")" "$(ratio "$e_m" "$float_mb")" \
      "$r2_s" "$(ratio "$r2_s" "$r_s")" "$s_s" "$(ratio "$s_s" "$r_s")" "$l_s" "$(ratio "$l_s" "$r_s")"
  done
done
