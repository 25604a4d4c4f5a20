# probe-range: reports, batches, QA gates and bad files.
set(R probe-range)
set(STAGE ${SHARED}/probes/openexr-images_StageEnvLatLong.exr)
set(KERNER ${SHARED}/probes/openexr-images_KernerEnvLatLong.exr)

cli_test(range.help RC 0 CMD "${R} --help" STDOUT "Usage:.*--require-dr")
cli_test(range.version RC 0 CMD "${R} --version" STDOUT "^probe-range ${PROJECT_VERSION}\n$")
cli_test(range.no-input RC 64 CMD "${R}" STDERR "inputs.*required")
cli_test(range.tsv-and-json RC 64 CMD "${R} --tsv --json ${SAMPLE}" STDERR "excludes")
cli_test(range.table RC 0 CMD "${R} ${SAMPLE}"
  STDOUT "^file +layout +size.*\n[^\n]*rooitou_park_1k.hdr +latlong +1024x512 +default-179 +1.17e\\+07 +23.5 .* sunny")
cli_test(range.json RC 0 CMD "${R} --json ${SAMPLE}"
  STDOUT "^{\"file\":[^\n]*\"dynamic_range_floor1\":11661100\\.0,\"horizontal_illuminance_lux\":354\\.[0-9]+,[^\n]*\"verdict\":\"sunny\"[^\n]*}\n$")
cli_test(range.tsv RC 0 CMD "${R} --tsv ${SAMPLE} ${SAMPLE}"
  STDOUT "^file\tlayout\tsize\tnits_rule\tdr_floor1\tstops\tdr_sky_floor1\tmax_cd_m2\thorizontal_lux\tsun_sky\tverdict\tdefects\n[^\n]*\tsunny\t-\n[^\n]*\tsunny\t-\n$"
  STDERR "^probe-range: 2 probes: 2 analysed, 0 unreadable, 2 reach the sunny range")
cli_test(range.stage-clipped RC 0 CMD "${R} --json -q ${STAGE}"
  STDOUT "\"sun_likely_clipped\":true,\"max_channel\":4096\\.0,\"near_max_pixels\":[0-9]+,\"plateau\":true")
cli_test(range.kerner-neutral-peak RC 0 CMD "${R} --json -q ${KERNER}" STDOUT "\"neutral_peak\":true")
cli_test(range.calibrate RC 0 CMD "${R} --json --calibrate-lux 10000 ${SAMPLE}"
  STDOUT "\"nits_rule\":\"calibrate-lux\".*\"horizontal_illuminance_lux\":10000[,.]")
# QA gates: exit 1 after reporting every file.
cli_test(range.require-dr-fails RC 1 CMD "${R} --require-dr 1e8 ${SAMPLE} ${STAGE} -q"
  STDOUT "rooitou.*\n.*StageEnvLatLong.*\n2 probes: 2 analysed, 0 unreadable, 1 reach the sunny range.*2 below the requirement")
cli_test(range.require-sunny-passes RC 0 CMD "${R} --require sunny -q ${SAMPLE}" STDOUT "sunny")
cli_test(range.require-partly-cloudy RC 1 CMD "${R} --require partly-cloudy --json -q ${SHARED}/probes/potsdamer_platz_1k.hdr"
  STDOUT "\"verdict\":\"low\".*\"meets_requirement\":false")
# A bad file is reported in its row; the others are still analysed; the status is the bad file's.
cli_test(range.batch-with-missing-file RC 66 CMD "${R} --json ${SAMPLE} nope.exr ${STAGE}"
  STDOUT "^{\"file\":\"[^\"]*rooitou[^\n]*\n{\"file\":\"nope.exr\",\"error\":\"[^\n]*No such file[^\n]*\",\"exit_status\":66}\n{\"file\":\"[^\"]*StageEnvLatLong[^\n]*\n$"
  STDERR "error: \"nope.exr\": No such file")
cli_test(range.bad-data-file RC 65 SETUP "echo garbage > in.hdr" CMD "${R} in.hdr ${SAMPLE}"
  STDOUT "in.hdr +- .* error.*\n.*rooitou.*sunny" STDERR "\"in.hdr\"")
cli_test(range.stdin RC 0 CMD "cat ${SAMPLE} | ${R} --json -" STDOUT "\"file\":\"-\".*\"verdict\":\"sunny\"")

# These read the real probes in PROBE_SHARED_DIR/probes, which are not vendored: without them (a
# Debian package build) they are reported as Disabled rather than failing.
if(NOT EXISTS ${STAGE} OR NOT EXISTS ${KERNER} OR NOT EXISTS ${SHARED}/probes/potsdamer_platz_1k.hdr)
  set_tests_properties(cli.range.stage-clipped cli.range.kerner-neutral-peak cli.range.require-dr-fails
    cli.range.require-partly-cloudy cli.range.batch-with-missing-file PROPERTIES DISABLED TRUE)
endif()
