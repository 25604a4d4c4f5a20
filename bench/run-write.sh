#!/bin/sh
# Benchmark of the EXR writer (libprobe/src/exr_core_writer.cpp): `probe-convert IN.hdr -o OUT.exr`
# (read RGBE, write half ZIP EXR) through the core-API + libdeflate writer, through OpenEXR's C++
# writer (PROBE_EXR_CORE=0), and `oiiotool IN.hdr -o OUT.exr` as the peer. Best wall time of 3 and
# peak RSS, output sizes. Not a test: run by hand on a quiet machine,
#   bench/run-write.sh [BUILD_DIR] [SIZES] [COMPRESSION]
# Inputs go to $BENCH_DIR (default /tmp/probe-bench, shared with bench/run.sh), outputs and
# timings to $BENCH_WRITE_DIR (default /tmp/probe-bench-write).
set -eu
build=${1:-build}
sizes=${2:-"2048 8192 16384"}
comp=${3:-zip}
inputs=${BENCH_DIR:-/tmp/probe-bench}
dir=${BENCH_WRITE_DIR:-/tmp/probe-bench-write}  # common.sh's best() keeps its timing file here
mkdir -p "$inputs" "$dir"
tool="$build/apps/probe-convert"
. "$(dirname "$0")/common.sh"
echo "# load: $(uptime | sed 's/.*load average: //')"
printf 'size\tcompression\tcore_s\tcore_MB\tcore_bytes\tcpp_s\tcpp_MB\tcpp_bytes\toiiotool_s\toiiotool_MB\toiiotool_bytes\tcpp/core\toiio/core\n'
for w in $sizes; do
  f="$inputs/sky_${w}_hdr.hdr"
  [ -f "$f" ] || "$build/bench/make_probe" "$w" hdr "$f"
  cat "$f" > /dev/null  # warm cache
  out="$dir/write_${w}.exr"
  set -- $(best env PROBE_EXR_CORE=1 "$tool" -q "$f" -o "$out" --compression "$comp"); c_s=$1; c_m=$2
  c_b=$(stat -c %s "$out")
  set -- $(best env PROBE_EXR_CORE=0 "$tool" -q "$f" -o "$out" --compression "$comp"); p_s=$1; p_m=$2
  p_b=$(stat -c %s "$out")
  set -- $(best oiiotool "$f" --compression "$comp" -d half -o "$out"); o_s=$1; o_m=$2
  o_b=$(stat -c %s "$out")
  rm -f "$out"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "${w}x$((w / 2))" "$comp" \
    "$c_s" "$c_m" "$c_b" "$p_s" "$p_m" "$p_b" "$o_s" "$o_m" "$o_b" \
    "$(awk -v a="$p_s" -v b="$c_s" 'BEGIN{printf "%.2f", a / b}')" \
    "$(awk -v a="$o_s" -v b="$c_s" 'BEGIN{printf "%.2f", a / b}')"
done
