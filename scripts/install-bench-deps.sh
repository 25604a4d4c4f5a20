#!/bin/sh
# Installs the real renderers and validators that probe-export's consumer checks and
# bench/run-export.sh use. Never needed by the normal build or test run: those checks skip
# with a message when a consumer is absent. Idempotent.
#   Python packages (mitsuba, usd-core) into a venv: $PROBE_BENCH_VENV
#     (default ~/.cache/probe-tools/bench-venv);
#   the Khronos glTF validator (npm) into $PROBE_BENCH_VENV/node;
#   Debian's blender when BLENDER=1 (large: ~300 MB with its dependencies).
set -eu
venv="${PROBE_BENCH_VENV:-$HOME/.cache/probe-tools/bench-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --upgrade pip >&2
"$venv/bin/python" -m pip install -q mitsuba usd-core numpy >&2
if command -v npm >/dev/null 2>&1; then
  npm install --silent --prefix "$venv/node" gltf-validator >&2
fi
if [ "${BLENDER:-0}" = 1 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y -qq --no-install-recommends blender >&2
fi
echo "install-bench-deps: venv $venv" >&2
