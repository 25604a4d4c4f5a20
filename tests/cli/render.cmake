# probe-render-sphere: options and errors, outputs, and --validate on a probe-sky sky
# before and after probe-sun-extract (the two must agree). Images are 64x64 at a few spp and
# validation uses 2e5 samples per point (MC noise ~0.1 %, against the 1 % tolerance).
set(RS probe-render-sphere)
set(RS_SKY "probe-sky --sun-elevation 40 --sun-azimuth 30 --width 128 --float -o in-sky.exr -q")
set(RS_CUT "${RS_SKY} && probe-sun-extract in-sky.exr -o in-cut.exr --lights-out in-lights.json -q")
set(RS_MC "sed -n 's/.*\"point\":\"sphere-top\",\"monte_carlo_lux\":\\([0-9.e+]*\\),.*/\\1/p'")

cli_test(render.help RC 0 CMD "${RS} --help" STDOUT "Usage:.*--sun-radius-deg.*--validate")
cli_test(render.version RC 0 CMD "${RS} --version" STDOUT "^probe-render-sphere ${PROJECT_VERSION}\n$")
cli_test(render.no-input RC 64 CMD "${RS}" STDERR "input.*required")
cli_test(render.no-output RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr" STDERR "give -o")
cli_test(render.bad-material RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr -o ok.exr --material velvet"
  STDERR "--material")
cli_test(render.bad-spp RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr -o ok.exr --spp 0" STDERR "--spp must be positive"
  CHECK "${NO_LEFTOVERS} && test ! -e ok.exr")
cli_test(render.camera-below-ground RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr -o ok.exr --camera-elevation-deg -30"
  STDERR "below the ground")
cli_test(render.missing-input RC 66 CMD "${RS} nope.exr -o ok.exr" STDERR "nope.exr")
cli_test(render.missing-lights RC 66 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --lights nope.json -o ok.exr"
  STDERR "nope.json")
# An image and its preview, atomically written, deterministic per seed and thread count.
cli_test(render.outputs RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-cut.exr --lights in-lights.json -o ok.exr --png ok.png --width 64 --height 64 --spp 4 --threads 2 -q && ${RS} in-cut.exr --lights in-lights.json -o ok2.exr --width 64 --height 64 --spp 4 --threads 1 -q"
  CHECK "test -s ok.exr && test -s ok.png && cmp ok.exr ok2.exr && grep -q -a 'probe:nitsPerUnit' ok.exr && rm ok2.exr && ${NO_LEFTOVERS}")
cli_test(render.time-report RC 0 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr -o ok.exr --width 32 --height 32 --spp 2 --material ggx --sun-radius-deg 0.27"
  STDERR "^probe-render-sphere: rendered 32x32 at 2 spp in [0-9.e-]+ s\n$")
# --validate: Monte Carlo illuminance within 1 % of the exact integrals, the sun in the map...
cli_test(render.validate-sun-in-map RC 0 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --validate --validate-samples 200000"
  STDOUT "^point +monte_carlo_lux +analytic_lux +rel_error\nsphere-top +[0-9.]+ +[0-9.]+ +-?[0-9.e-]+ %\nground +[0-9.]+ +[0-9.]+ +-?[0-9.e-]+ %\n$")
# ... and extracted as a light (delta, and a disk with BSDF-only sampling of the map); before and
# after agree within 1 %.
cli_test(render.validate-extracted RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-sky.exr --validate --validate-samples 200000 --json > ok-before.json && ${RS} in-cut.exr --lights in-lights.json --validate --validate-samples 200000 --json > ok-after.json && ${RS} in-cut.exr --lights in-lights.json --validate --validate-samples 200000 --sun-radius-deg 0.27 --sampling bsdf --json"
  STDOUT "^{\"file\":\"in-cut.exr\".*\"points\":\\[{\"point\":\"sphere-top\".*\"pass\":true},{\"point\":\"ground\".*\"pass\":true}\\],\"overlapping_lights\":\\[\\],\"pass\":true}\n$"
  CHECK "grep -q '\"pass\":true}$' ok-before.json && grep -q '\"pass\":true}$' ok-after.json && sh ${CMAKE_CURRENT_SOURCE_DIR}/rel.sh $(${RS_MC} ok-before.json) $(${RS_MC} ok-after.json) 0.01")
# A tolerance no Monte Carlo estimate meets: exit 1 after printing the table.
cli_test(render.validate-fails RC 1 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --validate --validate-samples 1000 --tolerance 1e-12"
  STDOUT "sphere-top .* FAIL\n" STDERR "validation failed")
# A real probe (the vendored sample, its sun at 10.5 deg) before and after extraction, and a cube
# map (KernerEnvCube of PROBE_SHARED_DIR/probes, not vendored: Disabled without it).
cli_test(render.validate-sample RC 0 SETUP "probe-sun-extract ${SAMPLE} -o in-cut.exr --lights-out in-lights.json -q > /dev/null"
  CMD "${RS} ${SAMPLE} --validate --validate-samples 200000 --json && ${RS} in-cut.exr --lights in-lights.json --validate --validate-samples 200000 --json"
  STDOUT "^{\"file\":\"[^\n]*rooitou_park_1k.hdr\".*\"pass\":true}\n{\"file\":\"in-cut.exr\".*\"pass\":true}\n$")
set(RS_CUBE ${SHARED}/probes/openexr-images_KernerEnvCube.exr)
cli_test(render.validate-cube RC 0 CMD "${RS} ${RS_CUBE} --validate --validate-samples 200000 --json"
  STDOUT "\"pass\":true}\n$" STDERR "alpha channel ignored")
if(NOT EXISTS ${RS_CUBE})
  set_tests_properties(cli.render.validate-cube PROPERTIES DISABLED TRUE)
endif()
# Tabulated BRDFs: the generator's file (its header and the theta grid halving towards the mirror)
# rendered; that the Lambert table renders the analytic Lambert is render_brdf_test's.
cli_test(render.make-table RC 0 SETUP "${RS_SKY}"
  CMD "${RS} --make-table paint --albedo 0.8 --roughness 0.05 -o ok.brdf && ${RS} in-sky.exr --material table:ok.brdf -o ok.exr --width 32 --height 32 --spp 2 -q"
  CHECK "head -1 ok.brdf | grep -qx 'probe-brdf/1' && grep -q '^theta_deg 0 0.1758 0.3516 ' ok.brdf && test -s ok.exr && ${NO_LEFTOVERS}")
cli_test(render.bad-table RC 65 SETUP "${RS_SKY} && echo nonsense > in.brdf" CMD "${RS} in-sky.exr --material table:in.brdf -o ok.exr"
  STDERR "in.brdf.*probe-brdf/1")
cli_test(render.missing-table RC 66 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --material table:nope.brdf -o ok.exr"
  STDERR "nope.brdf")
# Before and after extraction side by side (the paper's figures 4a/4b), both validated.
cli_test(render.compare RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-sky.exr --compare in-cut.exr --compare-lights in-lights.json -o ok.exr --png ok.png --width 48 --height 32 --spp 2 --validate --validate-samples 100000 --json"
  STDOUT "^{\"file\":\"in-sky.exr\".*\"pass\":true}\n{\"file\":\"in-cut.exr\".*\"pass\":true}\n$"
  STDERR "^probe-render-sphere: rendered 2 x 48x32 at 2 spp in [0-9.e-]+ s\n$" CHECK "test -s ok.exr && test -s ok.png && ${NO_LEFTOVERS}")
cli_test(render.compare-lights-alone RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --compare-lights x.json -o ok.exr"
  STDERR "--compare-lights needs --compare")
# A row of three spheres (diffuse, mirror, paint); an option before the probe takes one value.
cli_test(render.extra-spheres RC 0 SETUP "${RS_CUT} && ${RS} --make-table paint -o in.brdf"
  CMD "${RS} --extra-sphere mirror --extra-sphere table:in.brdf in-cut.exr --lights in-lights.json -o ok.exr --width 96 --height 32 --spp 2 -q"
  CHECK "test -s ok.exr && ${NO_LEFTOVERS}")
cli_test(render.too-many-spheres RC 64 SETUP "${RS_SKY}"
  CMD "${RS} in-sky.exr -o ok.exr --extra-sphere mirror --extra-sphere ggx --extra-sphere lambert" STDERR "at most two")

# The shipped tables (data/brdf) are what the documented generator makes.
cli_test(render.shipped-tables-match-generator RC 0
  CMD "probe-render-sphere --make-table lambert --albedo 0.8 -o l.brdf && probe-render-sphere --make-table paint --albedo 0.8 --roughness 0.1 -o p.brdf"
  CHECK "cmp l.brdf ${PROJECT_SOURCE_DIR}/data/brdf/lambert-0.8.brdf && cmp p.brdf ${PROJECT_SOURCE_DIR}/data/brdf/paint-0.8-0.1.brdf")

# Lights the map carries (a cut map's probe:lights) are used without --lights: the same
# validation, sample for sample, as with the lights file; --no-lights renders the map alone.
cli_test(render.embedded-lights RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-cut.exr --validate --validate-samples 20000 --json > ok-a.json && ${RS} in-cut.exr --lights in-lights.json --validate --validate-samples 20000 --json -q > ok-b.json"
  STDERR "\"in-cut.exr\": using the 1 light\\(s\\) it carries \\(probe:lights\\)"
  CHECK "cmp ok-a.json ok-b.json && grep -q '\"pass\":true}$' ok-a.json")
cli_test(render.no-lights RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-cut.exr --no-lights --validate --validate-samples 20000 --tolerance 0.05 --json -v"
  STDOUT "\"pass\":true}\n$" STDERR "in-cut.exr.*, 0 light\\(s\\)")
cli_test(render.no-lights-and-lights RC 64 SETUP "${RS_CUT}" CMD "${RS} in-cut.exr --no-lights --lights in-lights.json -o ok.exr"
  STDERR "excludes")
# Two renders made apart, put side by side: the halves are the renders, bit for bit.
cli_test(render.side-by-side RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-cut.exr -o in-a.exr --width 32 --height 24 --spp 2 -q && ${RS} in-sky.exr -o in-b.exr --width 40 --height 24 --spp 2 -q && ${RS} --side-by-side in-a.exr in-b.exr -o ok.exr --png ok.png && oiiotool ok.exr --cut 40x24+32+0 in-b.exr --diff && oiiotool ok.exr --cut 32x24+0+0 in-a.exr --diff"
  STDOUT "^Computing diff[^\n]*\nPASS\nComputing diff[^\n]*\nPASS\n$" CHECK "test -s ok.png && ${NO_LEFTOVERS}")
cli_test(render.side-by-side-heights RC 65 SETUP "${RS_SKY} && ${RS} in-sky.exr -o in-a.exr --width 8 --height 8 --spp 1 -q && ${RS} in-sky.exr -o in-b.exr --width 8 --height 6 --spp 1 -q"
  CMD "${RS} --side-by-side in-a.exr in-b.exr -o ok.exr" STDERR "in-b.exr.*6 pixels high" CHECK "test ! -e ok.exr && ${NO_LEFTOVERS}")
cli_test(render.side-by-side-with-probe RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --side-by-side a.exr b.exr -o ok.exr"
  STDERR "instead of a probe")
# A rough glass sphere beside a mirror (the lights as disks of the radius the lights file gives,
# so the mirror shows the sun); without disks a mirror is told it cannot show a delta light.
cli_test(render.dielectric RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-cut.exr --material dielectric --ior 1.5 --roughness 0.05 --extra-sphere mirror --light-disks -o ok.exr --width 48 --height 24 --spp 2 --max-depth 8"
  STDERR "rendered 48x24 at 2 spp in [0-9.e-]+ s\n$" CHECK "test -s ok.exr && ${NO_LEFTOVERS}")
cli_test(render.mirror-delta-note RC 0 SETUP "${RS_CUT}"
  CMD "${RS} in-cut.exr --material mirror -o ok.exr --width 8 --height 8 --spp 1"
  STDERR "delta lights are not seen in a mirror")
cli_test(render.bad-ior RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --material dielectric --ior 0.9 -o ok.exr" STDERR "--ior must be in \\(1, 4\\]")
cli_test(render.disks-and-radius RC 64 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --light-disks --sun-radius-deg 0.3 -o ok.exr"
  STDERR "excludes")
# The map sampled as one distribution (no light splitting) is the same light transport.
cli_test(render.validate-no-map-split RC 0 SETUP "${RS_SKY}" CMD "${RS} in-sky.exr --no-map-split --validate --validate-samples 200000 --json"
  STDOUT "\"pass\":true}\n$")
# Interrupted (make's SIGTERM, a closed terminal's SIGHUP): the tool dies of the signal
# (128 + 15, 128 + 1) and leaves neither its target nor its hidden temporary.
foreach(sig TERM:143 HUP:129)
  string(REPLACE ":" ";" pair ${sig})
  list(GET pair 0 name)
  list(GET pair 1 code)
  cli_test(render.interrupted-${name} RC 0 SETUP "${RS_SKY}"
    CMD "sh ${CMAKE_CURRENT_SOURCE_DIR}/interrupted.sh ${name} '^\\.ok\\.exr\\.' ${RS} in-sky.exr -o ok.exr --width 64 --height 64 --spp 1000000 -q"
    STDOUT "^status ${code}\nnothing left\n$" STDERR "^(Terminated|Hangup)?\n*$")
endforeach()
# Reading standard input when interrupted: the buffered copy ($TMPDIR/probe-stdin.*) goes too.
cli_test(render.interrupted-stdin RC 0 SETUP "${RS_SKY}"
  CMD "STDIN_FILE=in-sky.exr TMPDIR=. sh ${CMAKE_CURRENT_SOURCE_DIR}/interrupted.sh TERM '^probe-stdin' ${RS} - -o ok.exr -q"
  STDOUT "^status 143\nnothing left\n$" STDERR "^(Terminated)?\n*$")

# --validate checks the rig too: lights given with the uncut probe (its sun still in the map) are
# counted twice, and it says so.
cli_test(render.validate-warns-overlap RC 0
  CMD "probe-sky -q --width 256 --sun-elevation 35 -o in.exr > /dev/null && probe-sun-extract -q in.exr --lights-out in.l.json > /dev/null && probe-render-sphere in.exr --lights in.l.json --validate --validate-samples 2000"
  STDERR "light 1 \\([0-9.]+ lx\\) lies where the map still holds a source \\([0-9.]+ lx within 2° of it\\): it is counted twice")
