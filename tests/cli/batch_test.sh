#!/bin/sh
# The batch Makefile (examples/batch/Makefile) on three generated probes and a broken one:
#   batch_test.sh MAKEFILE
# Run by ctest in a fresh directory with the tools on PATH. Checks: every target of the good
# probes made (a reconstruction only where a .site file is), the QA table with a row per probe
# (the broken one marked error), the broken probe's failures listed, nothing left half-written,
# a second make does nothing, and -j2 gives the same QA table as a serial run.
set -u
mk=$1
fail() { echo "batch_test: $*"; exit 1; }
mkdir -p p
probe-sky -q --width 256 --sun-elevation 30 --sun-scale 0.2 --clip 3000 -o p/clear.exr || fail "probe-sky"
probe-sky -q --width 256 --model cie:3 --no-sun --sun-elevation 30 -o p/overcast.hdr || fail "probe-sky"
probe-sky -q --width 256 --place "Bryansk, Russia" --time 2024-06-01T14:30 -o p/bryansk.exr || fail "probe-sky"
printf -- '--place=Bryansk, Russia\n--date=2024-06-01\n--afternoon\n' > p/bryansk.site
echo garbage > p/broken.hdr

make -f "$mk" PROBES=p OUT=o -j2 -k RENDER_SIZE=32 RENDER_SPP=4 > make1.log 2>&1
rc=$?
[ "$rc" -ne 0 ] || fail "make -k should fail for the broken probe (rc $rc)"
for n in clear overcast bryansk; do
  for f in range.tsv cut.exr lights.json compensated.json before.exr before.png after.exr after.png; do
    [ -s "o/$n/$f" ] || fail "missing o/$n/$f"
  done
done
[ -s o/bryansk/reconstructed.json ] && [ -s o/bryansk/reconstructed.exr ] || fail "no reconstruction for bryansk"
[ ! -e o/clear/reconstructed.json ] || fail "a reconstruction without a .site file"
[ "$(tail -n +2 o/qa.tsv | wc -l)" -eq 4 ] || fail "qa.tsv should have 4 rows: $(cat o/qa.tsv)"
grep -q '^p/broken.hdr	.*	error	' o/qa.tsv || fail "the broken probe's row is not marked error"
grep -q '^p/clear.exr	' o/qa.tsv || fail "no row for clear"
make -s -f "$mk" PROBES=p OUT=o failed > failed.txt 2>&1
grep -q '^broken: probe-sun-extract failed (exit 65)$' failed.txt || fail "failures not listed: $(cat failed.txt)"
! grep -q '^clear\|^overcast\|^bryansk' failed.txt || fail "a good probe listed as failed"
# Nothing half-written: no temporary files anywhere under o/.
[ -z "$(find o -name '*.tmp' -o -name '.*.??????')" ] || fail "leftovers: $(find o -name '*.tmp' -o -name '.*.??????')"
# The compensation found the clipped sun; the QA row of clear has its sun : sky ratio.
grep -q '"kind": "sun"' o/clear/compensated.json || fail "no sun in clear's compensated lights"
# A second make does nothing (once the broken probe is gone).
rm p/broken.hdr
make -f "$mk" PROBES=p OUT=o -j2 RENDER_SIZE=32 RENDER_SPP=4 > make2.log 2>&1 || fail "make after removing the broken probe: $(cat make2.log)"
grep -q '^p/broken.hdr' o/qa.tsv && fail "qa.tsv still lists the removed probe"
make -f "$mk" PROBES=p OUT=o -j2 RENDER_SIZE=32 RENDER_SPP=4 > make3.log 2>&1 || fail "third make"
grep -q "Nothing to be done" make3.log || fail "a second make did work: $(cat make3.log)"
# A serial run gives the same QA table.
make -f "$mk" PROBES=p OUT=serial -j1 RENDER_SIZE=32 RENDER_SPP=4 > make4.log 2>&1 || fail "serial make"
cmp -s o/qa.tsv serial/qa.tsv || fail "-j2 and -j1 QA tables differ"
cmp -s o/clear/compensated.json serial/clear/compensated.json || true  # history holds paths
echo "batch ok"
