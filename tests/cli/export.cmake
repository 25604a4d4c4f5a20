# probe-export: every target from the sample's cut map, the copy, and every bad-input case.
set(X probe-export)
set(CUT "probe-sun-extract -q ${SAMPLE} -o cut.exr --lights-out lights.json > /dev/null")

cli_test(export.help RC 0 CMD "${X} --help" STDOUT "Usage:.*--target.*--copy-map")
cli_test(export.version RC 0 CMD "${X} --version" STDOUT "^probe-export ${PROJECT_VERSION}\n$")
cli_test(export.missing-target RC 64 CMD "${X} ${SAMPLE} -o rig.xml" STDERR "target.*required"
         CHECK "${NO_LEFTOVERS}")

foreach(t mitsuba blender usd gltf)
  cli_test(export.${t} RC 0 SETUP "${CUT}"
    CMD "mkdir out && ${X} cut.exr --target ${t} -o out/rig --json"
    STDOUT "\"target\":\"${t}\".*\"map\":\"../cut.exr\".*\"nits_rule\":\"file-probe:nitsPerUnit\".*\"lights\":1,\"baked_lights\":0"
    CHECK "test -s out/rig && grep -q '179 cd/m2 (rule file-probe:nitsPerUnit)' out/rig")
endforeach()
# USD and glTF carry the sun's illuminance in lux as the lights document gives it.
cli_test(export.usd-lux RC 0 SETUP "${CUT}" CMD "${X} cut.exr --target usd -o rig.usda -q"
  CHECK "lux=$(sed -n 's/.*\"illuminance_lux\": *\\([0-9.e+-]*\\).*/\\1/p' lights.json | head -1); grep -q \"float inputs:intensity = $lux\" rig.usda")
cli_test(export.pbrt-copy RC 0 SETUP "${CUT}"
  CMD "${X} cut.exr --target pbrt --copy-map --map-width 256 -o rig.pbrt --json -v && probe-range --json rig-map.exr"
  STDOUT "\"map\":\"rig-map.exr\".*\"map_layout\":\"equal-area\".*\n.*\"layout\":\"equal-area\",\"width\":256,\"height\":256"
  STDERR "converted to equal-area 256x256"
  CHECK "grep -q 'Rotate -120 1 1 1' rig.pbrt && grep -q '\"string filename\" \"rig-map.exr\"' rig.pbrt")
cli_test(export.from-stdin RC 0 SETUP "${CUT}"
  CMD "cat cut.exr | ${X} - --lights lights.json --target mitsuba --copy-map -o rig.xml -q"
  CHECK "test -s rig-map.exr && grep -q 'value=\"rig-map.exr\"' rig.xml")

# A baked light is in the map already: the scene says so and exports no light for it.
cli_test(export.baked RC 0 SETUP "${CUT} && probe-compensate cut.exr --bake --ratio 2 -o baked.exr -q"
  CMD "${X} baked.exr --target mitsuba -o rig.xml --json -v"
  STDOUT "\"lights\":0,\"baked_lights\":1" STDERR "baked light.*not exported"
  CHECK "! grep -q 'type=.directional' rig.xml && grep -q 'baked light(s) are in the map already' rig.xml")

# Bad input: clear message, documented status, nothing left behind.
cli_test(export.unknown-target RC 64 SETUP "${CUT}" CMD "${X} cut.exr --target maya -o rig.xml"
  STDERR "unknown export target \"maya\"; expected one of: mitsuba, blender, usd, gltf, pbrt"
  CHECK "test ! -e rig.xml")
cli_test(export.pbrt-needs-equal-area RC 64 SETUP "${CUT}" CMD "${X} cut.exr --target pbrt -o rig.pbrt"
  STDERR "pbrt reads equal-area maps.*--copy-map" CHECK "test ! -e rig.pbrt")
cli_test(export.unwritable-folder RC 73 SETUP "${CUT}" CMD "${X} cut.exr --target usd -o no/such/rig.usda"
  STDERR "no/such/rig.usda.*cannot create" CHECK "test ! -e no")
cli_test(export.lights-of-another-size RC 65
  SETUP "${CUT} && probe-convert -q cut.exr --width 512 -o small.exr"
  CMD "${X} small.exr --lights lights.json --target mitsuba -o rig.xml"
  STDERR "lights.json.*1024.*512" CHECK "test ! -e rig.xml")
cli_test(export.lights-at-another-nits RC 0 SETUP "${CUT}"
  CMD "${X} cut.exr --lights lights.json --nits-per-unit 358 --target usd -o rig.usda --json"
  STDOUT "\"nits_per_unit\":358" STDERR "nits per unit"
  CHECK "grep -q 'float inputs:intensity = 358' rig.usda")
cli_test(export.stdin-needs-copy RC 64 CMD "cat ${SAMPLE} | ${X} - --target usd -o rig.usda"
  STDERR "standard input.*--copy-map" CHECK "test ! -e rig.usda")

# The real consumers, when installed (scripts/install-bench-deps.sh); skipped otherwise.
foreach(t mitsuba usd gltf blender)
  add_test(NAME cli.export.consumer-${t}
    COMMAND ${CMAKE_COMMAND} -E env "PATH=${TOOLS_DIR}:$ENV{PATH}"
            sh ${CMAKE_CURRENT_SOURCE_DIR}/export_consumers.sh ${t} ${SAMPLE}
            ${CLI_WORK}/export.consumer-${t})
  set_tests_properties(cli.export.consumer-${t} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
