# probe-convert: conversions, pipelines and every bad-input case of the foundation issue.
set(C probe-convert)

cli_test(convert.help RC 0 CMD "${C} --help" STDOUT "Usage:.*--to.*--rotate-deg")
cli_test(convert.version RC 0 CMD "${C} --version" STDOUT "^probe-convert ${PROJECT_VERSION}\n$")
cli_test(convert.bad-option RC 64 CMD "${C} --frobnicate in.exr -o x.exr" STDERR "error: .*frobnicate")
cli_test(convert.missing-output-option RC 64 CMD "${C} ${SAMPLE}" STDERR "output.*required")
cli_test(convert.bad-layout-name RC 64 CMD "${C} ${SAMPLE} --to sphere -o x.exr"
         STDERR "sphere.*latlong" CHECK "${NO_LEFTOVERS}")

# A conversion to each layout and back keeps the horizontal illuminance (the summary says by
# how much; the JSON round trip below checks it numerically).
foreach(to cube-vcross cube-hcross cube-strip mirrorball angular)
  cli_test(convert.to-${to} RC 0
    CMD "${C} ${SAMPLE} --to ${to} -o x.exr && ${C} x.exr --layout ${to} --to latlong --width 1024 --json -o back.exr"
    STDOUT "\"input_layout\":\"${to}\".*\"horizontal_illuminance_lux_out\""
    CHECK "test -s x.exr && test -s back.exr")
endforeach()

# Why 0.5 %: the required round-trip bound for smooth skies; the sample has a sun at 10°.
cli_test(convert.roundtrip-illuminance RC 0
  CMD "${C} ${SAMPLE} --json -o same.exr > a.json && ${C} ${SAMPLE} --to cube-vcross -o c.exr && ${C} c.exr --to latlong --width 1024 --json -o back.exr > b.json && cat a.json b.json"
  STDOUT "horizontal_illuminance"
  CHECK "a=$(sed 's/.*horizontal_illuminance_lux_in.:\\([0-9.e+-]*\\).*/\\1/' a.json); b=$(sed 's/.*horizontal_illuminance_lux_out.:\\([0-9.e+-]*\\).*/\\1/' b.json); awk -v a=$a -v b=$b 'BEGIN{d=(b-a)/a; if (d<0) d=-d; exit !(d < 0.005)}'")

cli_test(convert.metadata-travels RC 0
  CMD "${C} ${SAMPLE} --orientation 20 --nits-per-unit 250 --rotate-deg 30 -o a.exr && ${C} a.exr --json -o b.exr"
  STDOUT "\"orientation_deg\":50[,.].*\"nits_per_unit\":250[,.].*\"nits_rule\":\"file-probe:nitsPerUnit\"")

cli_test(convert.calibrate-lux RC 0 CMD "${C} ${SAMPLE} --calibrate-lux 20000 --json -o a.exr"
  STDOUT "\"nits_rule\":\"calibrate-lux\".*\"horizontal_illuminance_lux_in\":(19999\\.9|20000)")
cli_test(convert.nan-option RC 64 CMD "${C} ${SAMPLE} --rotate-deg nan -o a.exr" STDERR "finite"
  CHECK "${NO_LEFTOVERS}")
cli_test(convert.nits-conflict RC 64 CMD "${C} ${SAMPLE} --calibrate-lux 2 --nits-per-unit 3 -o a.exr"
  STDERR "give one" CHECK "${NO_LEFTOVERS}")

cli_test(convert.stdin-stdout RC 0
  CMD "cat ${SAMPLE} | ${C} - --to cube-strip -o - > s.exr && ${C} s.exr --json -o t.hdr"
  STDOUT "\"input_layout\":\"cube-strip\"")
cli_test(convert.hdr-pfm-tif RC 0
  CMD "${C} ${SAMPLE} -o a.hdr && ${C} a.hdr -o a.pfm && ${C} a.pfm -o a.tif && ${C} a.tif --json -o b.exr"
  STDOUT "\"input_layout\":\"latlong\"")
cli_test(convert.preview RC 0 CMD "${C} ${SAMPLE} --preview-exposure -2 -o p.png && ${C} p.png --allow-ldr --json -o q.exr"
  STDOUT "latlong")

# Bad input (foundation issue): one-line message naming the file, documented status, no output.
cli_test(convert.missing-input RC 66 CMD "${C} nope.exr -o x.exr" STDERR "\"nope.exr\": No such file"
  CHECK "${NO_LEFTOVERS}")
cli_test(convert.empty-file RC 65 SETUP ": > in.exr" CMD "${C} in.exr -o x.exr" STDERR "\"in.exr\": empty file"
  CHECK "${NO_LEFTOVERS}")
cli_test(convert.not-an-image RC 65 SETUP "echo 'hello world, not a picture' > in.exr"
  CMD "${C} in.exr -o x.exr" STDERR "\"in.exr\"" CHECK "${NO_LEFTOVERS}")
cli_test(convert.truncated-exr RC 65
  SETUP "${C} ${SAMPLE} -o full.exr > /dev/null && n=$(wc -c < full.exr) && head -c $((n / 2)) full.exr > in.exr && rm full.exr"
  CMD "${C} in.exr -o x.exr" STDERR "\"in.exr\"" CHECK "${NO_LEFTOVERS}")
cli_test(convert.truncated-hdr RC 65
  SETUP "n=$(wc -c < ${SAMPLE}) && head -c $((n / 2)) ${SAMPLE} > in.hdr"
  CMD "${C} in.hdr -o x.exr" STDERR "\"in.hdr\".*row" CHECK "${NO_LEFTOVERS}")
cli_test(convert.ldr-refused RC 65
  SETUP "${C} ${SAMPLE} -o in.png > /dev/null"
  CMD "${C} in.png -o x.exr" STDERR "\"in.png\".*--allow-ldr" CHECK "${NO_LEFTOVERS}")
cli_test(convert.latlong-on-square RC 65
  SETUP "${C} ${SAMPLE} --to mirrorball -o in.exr > /dev/null"
  CMD "${C} in.exr --layout latlong -o x.exr" STDERR "\"in.exr\": a latlong image needs width = 2 × height" CHECK "${NO_LEFTOVERS}")
cli_test(convert.square-needs-layout RC 65
  SETUP "${C} ${SAMPLE} --to angular -o in.pfm > /dev/null"
  CMD "${C} in.pfm -o x.exr" STDERR "\"in.pfm\".*--layout" CHECK "${NO_LEFTOVERS}")
# 2×1 PFM, little endian: pixel 0 = (1, NaN, 1), pixel 1 = (1, 1, Inf).
set(NAN_PFM "printf 'PF\\n2 1\\n-1.0\\n\\000\\000\\200\\077\\000\\000\\300\\177\\000\\000\\200\\077\\000\\000\\200\\077\\000\\000\\200\\077\\000\\000\\200\\177' > in.pfm")
cli_test(convert.nan-refused RC 65 SETUP "${NAN_PFM}" CMD "${C} in.pfm -o x.exr"
  STDERR "\"in.pfm\": 1 NaN and 1 Inf .*pixel \\(0, 0\\).*--nan zero" CHECK "${NO_LEFTOVERS}")
cli_test(convert.nan-zero RC 0 SETUP "${NAN_PFM}" CMD "${C} in.pfm --nan zero -o ok.exr"
  STDOUT "latlong" STDERR "2 NaN/Inf channel values set to 0")
# 2×1 PFM with a negative channel (−1).
cli_test(convert.negative-warned RC 0
  SETUP "printf 'PF\\n2 1\\n-1.0\\n\\000\\000\\200\\277\\000\\000\\200\\077\\000\\000\\200\\077\\000\\000\\200\\077\\000\\000\\200\\077\\000\\000\\200\\077' > in.pfm"
  CMD "${C} in.pfm -o ok.exr" STDOUT "latlong" STDERR "1 negative channel values set to 0.*\\(0, 0\\)")
cli_test(convert.unwritable-output RC 73 CMD "${C} ${SAMPLE} -o /nonexistent-dir/x.exr"
  STDERR "\"/nonexistent-dir/x.exr\": cannot create")
cli_test(convert.output-is-directory RC 73 SETUP "mkdir out.exr"
  CMD "${C} ${SAMPLE} -o out.exr" STDERR "\"out.exr\": cannot create output: it is a directory")
cli_test(convert.output-is-input RC 64 SETUP "cp ${SAMPLE} in.hdr"
  CMD "${C} in.hdr -o in.hdr" STDERR "--in-place" CHECK "cmp in.hdr ${SAMPLE}")
cli_test(convert.in-place RC 0 SETUP "cp ${SAMPLE} in.hdr"
  CMD "${C} in.hdr --in-place -o in.hdr" STDOUT "latlong" CHECK "${NO_LEFTOVERS}")
# Colour spaces: to ACEScg and back keeps the illuminance (why 1e-4: two half-float roundings);
# the file says what it holds (chromaticities), and a preview refuses scene-referred options.
cli_test(convert.colorspace-roundtrip RC 0
  CMD "${C} ${SAMPLE} --json -o a.exr > a.json && ${C} a.exr --colorspace-out acescg -o c.exr && ${C} c.exr --colorspace-out lin_rec709 -o d.exr && ${C} d.exr --json -o e.exr > e.json && ${C} c.exr --json -o f.exr"
  STDOUT "\"luminance_weights_source\":\"file chromaticities\""
  CHECK "sh ${CMAKE_CURRENT_SOURCE_DIR}/rel.sh $(sed 's/.*horizontal_illuminance_lux_in.:\\([0-9.e+-]*\\).*/\\1/' e.json) $(sed 's/.*horizontal_illuminance_lux_in.:\\([0-9.e+-]*\\).*/\\1/' a.json) 0.0001")
cli_test(convert.preview-refuses-colorspace-out RC 64 CMD "${C} ${SAMPLE} --colorspace-out acescg -o p.png"
  STDERR "display-referred" CHECK "${NO_LEFTOVERS}")
# The readable summary: illuminance in and out and their signed change in per cent.
cli_test(convert.text-summary RC 0 CMD "${C} ${SAMPLE} --to cube-vcross -o x.exr"
  STDOUT "\n  horizontal illuminance [0-9.e+]+ lx in, [0-9.e+]+ lx out \\([-+][0-9.e+-]+ %\\)\n  nits per unit ")
# -o - into a pipe closed early (| head): the tool dies of SIGPIPE and leaves no copy of its
# output in $TMPDIR.
cli_test(convert.stdout-closed-pipe RC 0
  CMD "TMPDIR=. ${C} ${SAMPLE} --to cube-vcross -o - | head -c 100 > /dev/null"
  CHECK "${NO_LEFTOVERS}")
