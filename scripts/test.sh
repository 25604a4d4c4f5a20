#!/bin/sh
# Builds (installing dependencies if needed) and runs every test: unit, CLI and man-page tests.
set -eu
cd "$(dirname "$0")/.."
./scripts/build.sh
build=${PROBE_BUILD_DIR:-build}
cd "$build"
ctest -j "$(nproc)" --output-on-failure
