#!/bin/sh
# Creates the Python venv with Mitsuba 3 for bench/run-render.sh. Not run by CI.
#   bench/render/setup-mitsuba.sh [VENV]      (default build-bench/venv)
# drjit's LLVM back end needs libLLVM (Debian 12: libllvm14); run-render.sh points
# DRJIT_LIBLLVM_PATH at it.
set -eu
venv=${1:-$(dirname "$0")/../../build-bench/venv}
mitsuba=${MITSUBA_VERSION:-3.5.2}
if [ ! -e /usr/lib/x86_64-linux-gnu/libLLVM-14.so ]; then
  if [ "$(id -u)" = 0 ]; then apt-get install -y libllvm14; else sudo apt-get install -y libllvm14; fi
fi
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q "mitsuba==$mitsuba" numpy
DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-14.so \
  "$venv/bin/python" -c 'import mitsuba as mi; mi.set_variant("llvm_ad_rgb"); print("mitsuba", mi.__version__, "llvm_ad_rgb ok")'
