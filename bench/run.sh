#!/bin/sh
# Benchmarks of the readers + one photometry pass (bench/probe_pass) and of probe-range, against
# `oiiotool --stats` on the same files, side by side. Not a test: run by hand on a quiet machine,
#   bench/run.sh [BUILD_DIR] [SIZES]
# and copy the table into bench/README.md. Inputs go to $BENCH_DIR (default /tmp/probe-bench).
set -eu
build=${1:-build}
sizes=${2:-"2048 8192 16384"}
dir=${BENCH_DIR:-/tmp/probe-bench}
mkdir -p "$dir"
tool="$build/apps/probe-range"
. "$(dirname "$0")/common.sh"
printf 'size\tformat\tbytes\toiiotool_s\toiiotool_MB\tread_pass_s\tread_pass_MB\tpass_ratio\tprobe_range_s\tprobe_range_MB\trange_ratio\n'
for w in $sizes; do
  for fmt in zip piz dwaa none hdr; do
    ext=exr; [ "$fmt" = hdr ] && ext=hdr
    f="$dir/sky_${w}_${fmt}.${ext}"
    [ -f "$f" ] || "$build/bench/make_probe" "$w" "$fmt" "$f"
    cat "$f" > /dev/null  # warm cache
    set -- $(best oiiotool --stats "$f"); o_s=$1; o_m=$2
    set -- $(best "$build/bench/probe_pass" "$f"); r_s=$1; r_m=$2
    set -- $(best "$tool" -q "$f"); p_s=$1; p_m=$2
    r_ratio=$(awk -v a="$r_s" -v b="$o_s" 'BEGIN{printf "%.3f", a / b}')
    ratio=$(awk -v a="$p_s" -v b="$o_s" 'BEGIN{printf "%.3f", a / b}')
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "${w}x$((w / 2))" "$fmt" "$(stat -c %s "$f")" \
      "$o_s" "$o_m" "$r_s" "$r_m" "$r_ratio" "$p_s" "$p_m" "$ratio"
  done
done
