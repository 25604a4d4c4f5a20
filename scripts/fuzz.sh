#!/bin/sh
# Builds the libFuzzer harnesses (tests/fuzz, clang, ASan + UBSan) in ./build-fuzz and runs each
# for SECONDS (default 60) over a copy of its seed corpus, then prints one line per harness:
# seconds, executions, coverage (libFuzzer's cov: edges, ft: features) and the corpus size.
# A crash, leak, sanitizer report or timeout stops with its input saved in
# build-fuzz/findings/<harness>/ and this script fails. Usage: scripts/fuzz.sh [SECONDS]
# Environment: PROBE_FUZZ_BUILD_DIR (build-fuzz), PROBE_FUZZ_ONLY (a harness name, e.g. rgbe),
# PROBE_FUZZ_SEED (libFuzzer's -seed; unset: a new one each run), PROBE_WERROR (ON: compiler
# warnings are errors; scripts/test.sh sets it).
set -eu
cd "$(dirname "$0")/.."
seconds=${1:-60}
case $seconds in '' | *[!0-9]*) echo "usage: scripts/fuzz.sh [SECONDS]" >&2; exit 64 ;; esac
# clang: libFuzzer's compiler; libclang-rt-14-dev: its fuzzer and sanitizer runtimes.
./scripts/install-deps.sh clang libclang-rt-14-dev
build=${PROBE_FUZZ_BUILD_DIR:-build-fuzz}
if [ ! -f "$build/CMakeCache.txt" ]; then
  # -O1 -g1 as the sanitizer build (scripts/test.sh).
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPROBE_FUZZ=ON -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
fi
if [ -n "${PROBE_WERROR:-}" ]; then
  cmake -S . -B "$build" -DPROBE_WERROR="$PROBE_WERROR" >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target fuzz_harnesses
# Why: the corpus tests first, so a past finding that came back is reported as such.
(cd "$build" && ctest -j "$(nproc)" --output-on-failure -R '^fuzz\.')

work="$build/fuzz-work"
status=0
summary=""
for corpus in tests/fuzz/corpus/*/; do
  name=$(basename "$corpus")
  [ -z "${PROBE_FUZZ_ONLY:-}" ] || [ "$PROBE_FUZZ_ONLY" = "$name" ] || continue
  harness="$build/tests/fuzz/${name}_fuzz"
  # New inputs go to a scratch copy: the seed corpus in the tree stays small and reviewed.
  rm -rf "$work/$name"
  mkdir -p "$work/$name/corpus" "$build/findings/$name"
  cp "$corpus"/* "$work/$name/corpus/"
  log="$work/$name/log"
  # Why the limits: 4 KiB inputs keep executions fast (every format's header and first rows fit);
  # -timeout 10 flags an input that hangs; -rss_limit_mb 2048 one that allocates without bound.
  # shellcheck disable=SC2086
  if "$harness" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 ${PROBE_FUZZ_SEED:+-seed=$PROBE_FUZZ_SEED} \
    -print_final_stats=1 -artifact_prefix="$build/findings/$name/" \
    "$work/$name/corpus" >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (see $log)"
    status=1
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  corp=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  summary="$summary$(printf '%-10s %6ss %10s execs  cov %6s  ft %6s  corpus %5s  %s' \
    "$name" "$seconds" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result")
"
done
printf 'harness    seconds   executions  coverage\n%s' "$summary"
exit $status
