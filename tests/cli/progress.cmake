# Progress (--progress, --no-progress): nothing on stderr when it is not a terminal (each test's
# first run, the default under ctest), one line with --progress, and the same stdout and output
# bytes either way (the second run against the first, each in its own directory so that the
# outputs' names are the same too).
set(P_PCT "[0-9]+%")
set(P_SKY "probe-sky -q --sun-elevation 40 --sun-azimuth 30 --width 128 --float -o in.exr > /dev/null")
set(P_CUT "${P_SKY} && probe-sun-extract -q in.exr -o in.cut.exr --lights-out in.l.json > /dev/null")

# name, the command (run in a/ and then, with --progress, in b/), setup, the stderr pattern.
function(progress_test name cmd setup stderr)
  set(setup_args "")
  if(setup)
    set(setup_args SETUP "${setup}")
  endif()
  cli_test(progress.${name} RC 0 ${setup_args}
    CMD "mkdir a b && (cd a && ${cmd}) && (cd b && ${cmd} --progress)" STDERR "^\r${stderr}[^\n]*\n$"
    CHECK "diff -r a b")
endfunction()

progress_test(range "probe-range -q --json ${SAMPLE} ${SAMPLE} > out.json" ""
  "probe-range: [12]/2 rooitou_park_1k.hdr ${P_PCT}[^\n]*2/2 rooitou_park_1k.hdr 100%")
progress_test(convert "probe-convert -q ${SAMPLE} --to latlong -o out.exr > out.txt" ""
  "probe-convert: reading rooitou_park_1k.hdr ${P_PCT}[^\n]*100%")
progress_test(sun-extract "probe-sun-extract -q ../in.exr -o out.exr --lights-out out.json > out.txt" "${P_SKY}"
  "probe-sun-extract: reading in.exr ${P_PCT}[^\n]*100%")
progress_test(compensate
  "probe-compensate -q ../in.cut.exr --lights ../in.l.json --bake -o out.exr --lights-out out.json > out.txt"
  "${P_CUT}" "probe-compensate: reading in.cut.exr ${P_PCT}[^\n]*100%")
progress_test(reconstruct
  "probe-reconstruct -q ../in.cut.exr --lights ../in.l.json --lat 53.27 --lon 34.32 --date 2005-06-21 --afternoon -o out.exr --lights-out out.json > out.txt"
  "${P_CUT}" "probe-reconstruct: reading in.cut.exr ${P_PCT}[^\n]*100%")
progress_test(render-sphere "probe-render-sphere -q ../in.exr --width 32 --height 24 --spp 2 -o out.exr" "${P_SKY}"
  "probe-render-sphere: reading in.exr ${P_PCT}[^\n]*rendering [^\n]*100%")
progress_test(export "probe-export -q ../in.cut.exr --lights ../in.l.json --target pbrt --copy-map -o out.pbrt > out.txt"
  "${P_CUT}" "probe-export: reading in.cut.exr ${P_PCT}[^\n]*100%")
progress_test(sky "probe-sky -q --sun-elevation 40 --width 256 -o out.exr --truth out.t.json > out.txt" ""
  "probe-sky: rendering ${P_PCT}[^\n]*100%")

# On a terminal (script(1) gives the tool one): shown by default, silenced by --no-progress.
find_program(SCRIPT script)
if(SCRIPT)
  cli_test(progress.range.terminal RC 0
    CMD "${SCRIPT} -qec 'probe-range --json ${SAMPLE} > a.json' /dev/null"
    STDOUT "^\rprobe-range: 1/1 rooitou_park_1k.hdr ${P_PCT}.*100%[^\n]*\n$"
    CHECK "probe-range --json ${SAMPLE} > b.json && cmp a.json b.json")
  cli_test(progress.range.terminal-no-progress RC 0
    CMD "${SCRIPT} -qec 'probe-range --json --no-progress ${SAMPLE} > a.json' /dev/null" STDOUT "^$")
  # Results written to the terminal too: the progress line is ended (at 100 %) before the
  # table, and nothing is drawn after it.
  cli_test(progress.range.terminal-table RC 0
    CMD "${SCRIPT} -qec 'probe-range ${SAMPLE} ${SAMPLE}' /dev/null"
    STDOUT "^\rprobe-range: 1/2 [^\n]*2/2 rooitou_park_1k.hdr 100%[^\n]*\n+file +layout[^\r]*\r?\n[^\r]*\r?\n[^\r]*\r?\n2 probes: [^\r\n]*\r?\n$")
  cli_test(progress.range.terminal-quiet RC 0
    CMD "${SCRIPT} -qec 'probe-range -q --json ${SAMPLE} > a.json' /dev/null" STDOUT "^$")
  cli_test(progress.range.terminal-quiet-progress RC 0
    CMD "${SCRIPT} -qec 'probe-range -q --progress --json ${SAMPLE} > a.json' /dev/null"
    STDOUT "^\rprobe-range: 1/1 rooitou_park_1k.hdr ${P_PCT}.*100%[^\n]*\n$")
endif()

# The tool with nothing long to report does not take the options.
cli_test(progress.sunpos-refuses RC 64 CMD "probe-sunpos --progress" STDERR "not expected: --progress")
