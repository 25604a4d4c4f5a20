#!/bin/sh
# Prints libprobe's include graph between layers (one line per pair: count, from -> to) and fails
# when a layer includes a higher one. The order is docs/architecture.md's:
#   core < io < colour < photometry < probe < sky < capture < sun < reconstruct < render < export < pipeline
# ("probe" is probe/probe.h and src/probe.cpp.)
# Public includes are "probe/<layer>/...", private ones "<layer>/..." (libprobe/src); the
# generated "probe/version.h" and the plugin's own headers belong to no layer. Usage:
#   scripts/layers.sh [SOURCE_DIR]      (default: this checkout)
set -eu
root=${1:-$(dirname "$0")/..}
cd "$root/libprobe"
grep -rn '^#include "' include/probe src oiio | awk -F: '
  BEGIN {
    n = split("core io colour photometry probe sky capture sun reconstruct render export pipeline", names, " ")
    for (i = 1; i <= n; i++) rank[names[i]] = i
  }
  {
    file = $1
    if (file ~ /^oiio\//) from = "oiio"
    else { split(file, p, "/"); from = (p[1] == "include") ? p[3] : p[2] }
    if (from == "probe.h" || from == "probe.cpp") from = "probe"
    inc = $0; sub(/^[^"]*"/, "", inc); sub(/".*$/, "", inc)
    split(inc, q, "/")
    to = (q[1] == "probe") ? q[2] : q[1]
    if (to == "probe.h") to = "probe"
    if (!(to in rank)) next
    pairs[from " -> " to]++
    if (from in rank && rank[to] > rank[from]) {
      printf "upward include: %s:%s includes %s (%s above %s)\n", file, $2, inc, to, from
      bad = 1
    }
  }
  END {
    for (k in pairs) printf "%5d %s\n", pairs[k], k | "sort -k2"
    close("sort -k2")
    exit bad
  }'
