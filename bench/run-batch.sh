#!/bin/sh
# Benchmark of a probe library through examples/batch/Makefile, against the bare reads of the
# same files. Not a test: run by hand on a quiet machine,
#   bench/run-batch.sh [BUILD_DIR] [COUNT] [WIDTH] [JOBS]
# (defaults: build, 100, 2048, 2) and copy the lines into bench/README.md ("Batch").
#
# The library: COUNT skies made by probe-sky, each a different capture as a camera would damage
# it (sun elevation and azimuth, sensor noise, the sun clipped at the camera maximum or
# under-exposed, a skyline or foliage, and the EXR compression or .hdr, all cycling), in
# $BENCH_DIR/batch-WIDTH/probes (made once, kept).
#
# Timed, each over the whole library with make -jJOBS, best of $RUNS (3; the outputs removed between
# runs so that make does all the work):
#   bare      bench/probe_pass on each file: open, decode, one streaming photometry pass (the
#             least a tool that reads the file can do), one process per file as make runs them;
#   qa        make qa.tsv: the analysis rule on each (probe-sun-extract --qa-tsv, which makes
#             the cut map and the lights in the same read);
#   rules     make qa.tsv and every compensated.json: the analysis and extraction, then
#             probe-compensate on each.
# Reported: wall s and CPU s (user + sys, of make and its children), seconds per probe, and
# the ratios rules / bare and qa / bare (wall and CPU). The Makefile's variables pass through the
# environment: CUT_FORMAT=probe bench/run-batch.sh ... times .hdr probes' cut maps as cut.hdr.
set -eu
build=$(cd "${1:-build}" && pwd)
count=${2:-100}
width=${3:-2048}
jobs=${4:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${BENCH_DIR:-/tmp/probe-bench}/batch-$width
mkdir -p "$dir/probes"
PATH=$build/apps:$PATH
export PATH

# The library (made once). Cycles of coprime lengths give COUNT distinct captures.
i=0
while [ "$i" -lt "$count" ]; do
  name=$(printf 'p%03d' "$i")
  if [ -z "$(ls "$dir/probes/$name".* 2>/dev/null)" ]; then
    el=$((5 + (i * 7) % 70))
    az=$(((i * 37) % 360))
    set -- --sun-elevation "$el" --sun-azimuth "$az" --width "$width" --seed "$i" --noise 0.01
    case $((i % 4)) in
      0) set -- "$@" --clip 5000 ;;        # the sun clipped flat at the camera's maximum
      1) set -- "$@" --sun-scale 0.05 ;;   # the sun under-exposed
      2) set -- "$@" --buildings-deg 12 ;; # a skyline
      3) set -- "$@" --trees 0.3 ;;        # foliage
    esac
    case $((i % 5)) in
      0) ext=exr; set -- "$@" --compression zip ;;
      1) ext=exr; set -- "$@" --compression piz ;;
      2) ext=hdr ;;
      3) ext=exr; set -- "$@" --compression dwaa ;;
      4) ext=exr; set -- "$@" --compression zips ;;
    esac
    probe-sky -q "$@" -o "$dir/probes/$name.$ext" > /dev/null
  fi
  i=$((i + 1))
done

# The bare reads, as make runs them (one process a file, JOBS at once).
cat > "$dir/bare.mk" <<EOF
files := \$(sort \$(wildcard $dir/probes/*.exr $dir/probes/*.hdr))
all: \$(files:$dir/probes/%=$dir/bare/%.txt)
$dir/bare/%.txt: $dir/probes/%
	@mkdir -p \$(@D)
	$build/bench/probe_pass \$< > \$@
EOF

# Wall and CPU seconds of one run of make (after removing what it makes), best of $RUNS (default
# 3) by wall.
timed() {
  out=$1
  shift
  best_w=999999
  best_c=0
  for _ in $(seq "${RUNS:-3}"); do
    rm -rf "$out"
    cat "$dir"/probes/* > /dev/null  # warm cache
    /usr/bin/time -f '%e %U %S' -o "$dir/t" "$@" > /dev/null 2> "$dir/log" || {
      cat "$dir/log" >&2
      exit 1
    }
    read -r w u s < "$dir/t"
    c=$(awk -v u="$u" -v s="$s" 'BEGIN{printf "%.2f", u + s}')
    if awk -v a="$w" -v b="$best_w" 'BEGIN{exit !(a < b)}'; then best_w=$w; best_c=$c; fi
  done
  echo "$best_w $best_c"
}

targets=$(cd "$dir/probes" && for f in *; do printf '%s/out/%s/compensated.json ' "$dir" "${f%.*}"; done)

load=$(cut -d' ' -f1-3 /proc/loadavg)
set -- $(timed "$dir/bare" make -s -f "$dir/bare.mk" -j"$jobs"); bare_w=$1; bare_c=$2
lib="make -s -f $root/examples/batch/Makefile -j$jobs PROBES=$dir/probes OUT=$dir/out"
# shellcheck disable=SC2086
set -- $(timed "$dir/out" $lib "$dir/out/qa.tsv"); qa_w=$1; qa_c=$2
# shellcheck disable=SC2086
set -- $(timed "$dir/out" $lib "$dir/out/qa.tsv" $targets); rules_w=$1; rules_c=$2
n=$(ls "$dir/probes" | wc -l)
printf 'probes\t%s x %dx%d (make -j%s; load at start %s)\n' "$n" "$width" $((width / 2)) "$jobs" "$load"
printf 'step\twall_s\tcpu_s\twall_s_per_probe\tcpu_s_per_probe\twall_vs_bare\tcpu_vs_bare\n'
for row in "bare $bare_w $bare_c" "qa $qa_w $qa_c" "rules $rules_w $rules_c"; do
  set -- $row
  awk -v name="$1" -v w="$2" -v c="$3" -v n="$n" -v bw="$bare_w" -v bc="$bare_c" \
    'BEGIN{printf "%s\t%.2f\t%.2f\t%.4f\t%.4f\t%.2f\t%.2f\n", name, w, c, w / n, c / n, w / bw, c / bc}'
done
