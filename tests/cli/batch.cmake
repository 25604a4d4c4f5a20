# The batch Makefile over a generated probe library: examples/batch/Makefile.
cli_test(batch.library RC 0
  CMD "sh ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh ${PROJECT_SOURCE_DIR}/examples/batch/Makefile"
  STDOUT "batch ok\n$")
# EXPORT=...: every corrected probe's scene for each renderer named; a second make does nothing.
cli_test(batch.export RC 0
  SETUP "mkdir probes && cp ${SAMPLE} probes/"
  CMD "make -s -f ${PROJECT_SOURCE_DIR}/examples/batch/Makefile PROBES=probes OUT=out EXPORT=mitsuba,gltf,pbrt RENDER_SIZE=16 RENDER_SPP=1 PREVIEWS=no && make -f ${PROJECT_SOURCE_DIR}/examples/batch/Makefile PROBES=probes OUT=out EXPORT=mitsuba,gltf,pbrt RENDER_SIZE=16 RENDER_SPP=1 PREVIEWS=no"
  STDOUT "Nothing to be done"
  CHECK "d=out/rooitou_park_1k; grep -q 'value=\"cut.exr\"' $d/rig-mitsuba.xml && test -s $d/rig-gltf.gltf && grep -q 'rig-pbrt-map.exr' $d/rig-pbrt.pbrt && test -s $d/rig-pbrt-map.exr")
# CUT_FORMAT=probe: an .hdr probe's cut map is cut.hdr (patched: its scanlines copied), and every
# later step and scene uses it; a second make does nothing.
cli_test(batch.cut-format-probe RC 0
  SETUP "mkdir probes && cp ${SAMPLE} probes/"
  CMD "make -s -f ${PROJECT_SOURCE_DIR}/examples/batch/Makefile PROBES=probes OUT=out CUT_FORMAT=probe EXPORT=mitsuba,pbrt RENDER_SIZE=16 RENDER_SPP=1 PREVIEWS=no && make -f ${PROJECT_SOURCE_DIR}/examples/batch/Makefile PROBES=probes OUT=out CUT_FORMAT=probe EXPORT=mitsuba,pbrt RENDER_SIZE=16 RENDER_SPP=1 PREVIEWS=no"
  STDOUT "Nothing to be done"
  CHECK "d=out/rooitou_park_1k; test -s $d/cut.hdr && test ! -e $d/cut.exr && grep -q 'value=\"cut.hdr\"' $d/rig-mitsuba.xml && test -s $d/compensated.json && test -s $d/after.exr && test -s $d/rig-pbrt-map.exr")
