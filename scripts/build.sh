#!/bin/sh
# Installs what is missing (Debian 12 packages), then configures and builds in ./build.
# Idempotent: a second run only rebuilds what changed. PROBE_WERROR=ON (scripts/test.sh) makes
# compiler warnings errors, also in an existing build directory.
set -eu
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
build=${PROBE_BUILD_DIR:-build}
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
if [ -n "${PROBE_WERROR:-}" ]; then
  cmake -S . -B "$build" -DPROBE_WERROR="$PROBE_WERROR" >/dev/null
fi
cmake --build "$build" -j "$(nproc)"
