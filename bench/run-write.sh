#!/bin/sh
# Benchmark of the EXR writer (libprobe/src/io/exr_core_writer.cpp): `probe-convert IN.hdr -o OUT.exr`
# (read RGBE, two photometry passes, write half EXR) through the core-API + libdeflate writer,
# through OpenEXR's C++ writer (PROBE_EXR_CORE=0), and `oiiotool IN.hdr -o OUT.exr` as the peer.
# For each: best wall time of 3 (s), the CPU time (user + sys, s) of that run — steadier than
# wall time on a shared machine — peak RSS (MB) and the output's size (bytes). Not a test: run
# by hand on a quiet machine,
#   bench/run-write.sh [BUILD_DIR] [SIZES] [COMPRESSION]
# Inputs go to $BENCH_DIR (default /tmp/probe-bench, shared with bench/run.sh), outputs and
# timings to $BENCH_WRITE_DIR (default /tmp/probe-bench-write).
set -eu
build=${1:-build}
sizes=${2:-"2048 8192 16384"}
comp=${3:-zip}
inputs=${BENCH_DIR:-/tmp/probe-bench}
dir=${BENCH_WRITE_DIR:-/tmp/probe-bench-write}
mkdir -p "$inputs" "$dir"
tool="$build/apps/probe-convert"

# Prints "wall cpu MB" of the fastest of 3 runs of "$@".
best3() {
  b=999999; c=0; m=0
  for _ in 1 2 3; do
    /usr/bin/time -f '%e %U %S %M' -o "$dir/t" "$@" > /dev/null 2>&1 || true
    read -r s u y k < "$dir/t"
    if awk -v a="$s" -v b="$b" 'BEGIN{exit !(a < b)}'; then
      b=$s; c=$(awk -v a="$u" -v b="$y" 'BEGIN{printf "%.2f", a + b}'); m=$((k / 1024))
    fi
  done
  echo "$b $c $m"
}

echo "# load before: $(uptime | sed 's/.*load average: //')"
printf 'size\tcomp\tcore_s\tcore_cpu\tcore_MB\tcore_bytes\tcpp_s\tcpp_cpu\tcpp_MB\tcpp_bytes\toiio_s\toiio_cpu\toiio_MB\toiio_bytes\n'
for w in $sizes; do
  f="$inputs/sky_${w}_hdr.hdr"
  [ -f "$f" ] || "$build/bench/make_probe" "$w" hdr "$f"
  cat "$f" > /dev/null  # warm cache
  out="$dir/write_${w}.exr"
  set -- $(best3 env PROBE_EXR_CORE=1 "$tool" -q "$f" -o "$out" --compression "$comp")
  core="$1	$2	$3	$(stat -c %s "$out")"
  set -- $(best3 env PROBE_EXR_CORE=0 "$tool" -q "$f" -o "$out" --compression "$comp")
  cpp="$1	$2	$3	$(stat -c %s "$out")"
  set -- $(best3 oiiotool "$f" --compression "$comp" -d half -o "$out")
  oiio="$1	$2	$3	$(stat -c %s "$out")"
  rm -f "$out"
  printf '%s\t%s\t%s\t%s\t%s\n' "${w}x$((w / 2))" "$comp" "$core" "$cpp" "$oiio"
done
echo "# load after: $(uptime | sed 's/.*load average: //')"
