#!/bin/sh
# The library run: every real probe, and each one again in every EXR form OpenEXR 3.1 writes
# (tests/helpers/exr_variants: ten compressions, float pxr24/b44, tiled, mip-mapped, multi-part,
# luminance/chroma, luminance) and as .hdr and .pfm, through the batch Makefile (a .site for each,
# so probe-reconstruct runs too) and probe-convert:
#   library_run.sh MAKEFILE EXR_VARIANTS PROBES_DIR
# Run by ctest in a fresh directory with the tools on PATH. Checks: every probe ends in exit 0 or
# a documented refusal (65 bad data, 66 unreadable) with its reason on stderr, never an internal
# error (70) or a signal; the QA table has a row for each probe. Prints each refusal.
set -u
mk=$1 gen=$2 probes=$3
fail() { echo "library_run: $*"; exit 1; }
mkdir -p lib small
# Why small: 16 probes in 22 forms each through five tools must stay well under a minute on 2
# cores; 128 columns still give the sun a few pixels (1.4° each) for the extraction.
for p in "$probes"/*.hdr "$probes"/*.exr; do
  [ -e "$p" ] || continue
  f=$(basename "$p"); n=${f%.*}
  ln -s "$p" "lib/$f"
  w=128
  case $(probe-range -q --tsv "$p" 2> /dev/null | tail -n 1 | cut -f 2) in cube*) w=32 ;; esac
  # A probe the tools cannot read has no variants; the run below shows how it is refused.
  probe-convert -q "$p" --width $w --float -o "small/$n.exr" > /dev/null 2>&1
  rc=$?
  case $rc in
    0) ;;
    65|66) continue ;;
    *) fail "probe-convert $p: exit $rc" ;;
  esac
  "$gen" "small/$n.exr" "lib/$n" > /dev/null || fail "exr_variants $p"
  probe-convert -q "small/$n.exr" -o "lib/$n-hdr.hdr" > /dev/null || fail "probe-convert $n to .hdr"
  probe-convert -q "small/$n.exr" -o "lib/$n-pfm.pfm" > /dev/null || fail "probe-convert $n to .pfm"
done
count=$(ls lib | wc -l)
[ "$count" -gt 0 ] || fail "no probes in $probes"
# A site for each, so probe-reconstruct runs too (a probe without a sun is refused, 65).
for p in lib/*; do
  f=$(basename "$p")
  printf -- '--place=Bryansk, Russia\n--date=2024-06-01\n--afternoon\n' > "lib/${f%.*}.site"
done

# Why PREVIEWS=no: a PNG loads OpenImageIO (~0.3 s of CPU), the whole run's time twice over.
make -f "$mk" PROBES=lib OUT=out -j2 -k RENDER_SIZE=16 RENDER_SPP=2 PREVIEWS=no > make.log 2>&1
# probe-convert is not in the Makefile: each probe to a cube cross, two at a time.
mkdir -p conv
ls lib | grep -v '[.]site$' | xargs -P 2 -I {} sh -c 'probe-convert -q "lib/$1" --to cube-vcross --width 48 -o "conv/$1.exr" > /dev/null 2> "conv/$1.err" || echo "$1: probe-convert failed (exit $?)" > "conv/$1.failed"' sh {}
cat conv/*.err >> make.log
cat conv/*.failed > convert.failed 2>/dev/null

# Every failure is a documented refusal with its reason.
cat out/failed/* convert.failed 2>/dev/null > refusals.txt
while read -r line; do
  rc=${line##*exit }
  rc=${rc%)}
  case $rc in
    65|66) ;;
    *) fail "not a documented refusal: $line" ;;
  esac
  # Its reason: the tool's error line, naming the probe's file or one made from it.
  name=${line%%: *}
  grep -q -E "^probe-[a-z-]*: error: \"[^\"]*/$name([./][^\"]*)?\": " make.log || fail "no reason for: $line"
  echo "refused: $line"
done < refusals.txt
! grep -q 'internal error\|Segmentation\|Aborted\|terminate called' make.log || fail "a crash: $(grep -m 3 'internal error\|Segmentation\|Aborted\|terminate' make.log)"
# The QA table: the header and one row per probe, each naming its file.
[ "$(tail -n +2 out/qa.tsv | wc -l)" -eq "$count" ] || fail "qa.tsv has $(tail -n +2 out/qa.tsv | wc -l) rows for $count probes"
for p in lib/*.exr lib/*.hdr lib/*.pfm; do
  grep -q "^$p	" out/qa.tsv || fail "no QA row for $p"
done
echo "library ok: $count probes, $(wc -l < refusals.txt) refusals"
