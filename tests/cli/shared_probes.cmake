# The real probes in PROBE_SHARED_DIR/probes: every one reads and converts, and the
# OpenEXR sample pairs give the same horizontal illuminance in either layout. They are not
# vendored, so a build without ../shared beside the checkout (a Debian package build) has no
# per-probe tests and reports the pair tests as Disabled.
if(NOT IS_DIRECTORY ${SHARED}/probes)
  message(STATUS "${SHARED}/probes not found: CLI tests on the real probes are disabled")
endif()
file(GLOB SHARED_PROBES ${SHARED}/probes/*.hdr ${SHARED}/probes/*.exr)
foreach(p ${SHARED_PROBES})
  get_filename_component(n ${p} NAME_WE)
  # The OpenEXR samples are RGBA: the one warning allowed is the ignored alpha.
  cli_test(shared.${n} RC 0 CMD "probe-convert ${p} --to latlong --width 256 -o x.exr --json 2>&1"
    STDOUT "^(probe-convert: warning: [^\n]*alpha channel ignored\n)?{\"input\".*\"output_layout\":\"latlong\"[^\n]*\n$")
endforeach()

# Why 1 %: the required bound; the cube and lat-long files are resamplings of one capture.
foreach(pair Kerner Stage)
  set(cube ${SHARED}/probes/openexr-images_${pair}EnvCube.exr)
  set(ll ${SHARED}/probes/openexr-images_${pair}EnvLatLong.exr)
  cli_test(shared.${pair}-cube-vs-latlong RC 0
    CMD "probe-convert -q ${cube} --json -o c.exr > c.json && probe-convert -q ${ll} --json -o l.exr > l.json"
    CHECK "a=$(sed 's/.*horizontal_illuminance_lux_in.:\\([0-9.e+-]*\\).*/\\1/' c.json); b=$(sed 's/.*horizontal_illuminance_lux_in.:\\([0-9.e+-]*\\).*/\\1/' l.json); echo $a $b; awk -v a=$a -v b=$b 'BEGIN{d=(b-a)/a; if (d<0) d=-d; exit !(d < 0.01)}'")
  if(NOT EXISTS ${cube} OR NOT EXISTS ${ll})
    set_tests_properties(cli.shared.${pair}-cube-vs-latlong PROPERTIES DISABLED TRUE)
  endif()
endforeach()

# The library run: every real probe, and each in every EXR form OpenEXR 3.1 writes, in .hdr and
# in .pfm, through the batch Makefile and probe-convert; each ends in exit 0 or a documented
# refusal (library_run.sh). Two processors: its make runs -j2.
cli_test(shared.library-run RC 0
  CMD "sh ${CMAKE_CURRENT_SOURCE_DIR}/library_run.sh ${PROJECT_SOURCE_DIR}/examples/batch/Makefile $<TARGET_FILE:exr_variants> ${SHARED}/probes"
  STDOUT "library ok: [0-9]+ probes, [0-9]+ refusals\n$")
set_tests_properties(cli.shared.library-run PROPERTIES PROCESSORS 2 TIMEOUT 900)
if(NOT IS_DIRECTORY ${SHARED}/probes)
  set_tests_properties(cli.shared.library-run PROPERTIES DISABLED TRUE)
endif()
