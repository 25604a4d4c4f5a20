#!/bin/sh
# Builds (installing dependencies if needed) and runs every test: unit, CLI and man-page tests;
# then the unit and CLI tests again built with AddressSanitizer + UndefinedBehaviorSanitizer in
# ./build-asan, and each fuzz harness for PROBE_FUZZ_SECONDS (default 20) over its corpus
# (scripts/fuzz.sh, ./build-fuzz). Each phase's wall time goes to stderr. Every build has
# PROBE_WERROR=ON: a compiler warning fails the run.
set -eu
cd "$(dirname "$0")/.."
start=$(date +%s)
phase() { echo "test.sh: $1 done after $(($(date +%s) - start)) s" >&2; }

PROBE_WERROR=ON ./scripts/build.sh
build=${PROBE_BUILD_DIR:-build}
(cd "$build" && ctest -j "$(nproc)" --output-on-failure)
phase "build and tests"

asan=${PROBE_ASAN_BUILD_DIR:-build-asan}
if [ ! -f "$asan/CMakeCache.txt" ]; then
  # Why -O1 -g1: ASan's advice (fast enough, exact stack traces from line tables), and it
  # compiles in much less time than -O2 -g.
  cmake -S . -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPROBE_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
fi
cmake -S . -B "$asan" -DPROBE_WERROR=ON >/dev/null
cmake --build "$asan" -j "$(nproc)"
phase "sanitizer build"
# Every test runs (under ASan the suite takes about 1.6 times as long). Leaks fail too, but for
# the memory kept on purpose that tests/sanitizers/lsan.supp lists.
supp="$(pwd)/tests/sanitizers/lsan.supp"
(cd "$asan" && ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1 \
  LSAN_OPTIONS="suppressions=$supp:use_tls=0:print_suppressions=0" UBSAN_OPTIONS=print_stacktrace=1 \
  ctest -j "$(nproc)" --output-on-failure)
phase "sanitizer tests"

# Why a fixed seed: the test command must give the same verdict on the same tree; a finding is then
# reproducible, and exploring with new seeds is scripts/fuzz.sh's job when run by hand.
PROBE_WERROR=ON PROBE_FUZZ_SEED=${PROBE_FUZZ_SEED:-1} ./scripts/fuzz.sh "${PROBE_FUZZ_SECONDS:-20}"
phase "fuzzing"
