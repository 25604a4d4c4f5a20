# probe-sun-extract: exit codes, outputs and their metadata, the JSON report, round
# trips through probe-sky's truth, and the real probes in PROBE_SHARED_DIR/probes (sun found at its
# brightest pixel where MANIFEST.tsv says one is visible, no sun where it says there is none).
set(X probe-sun-extract)
set(REL "sh ${CMAKE_CURRENT_SOURCE_DIR}/rel.sh")
set(SUN_AT "sh ${CMAKE_CURRENT_SOURCE_DIR}/sun_at.sh")
# A successful run leaves no temporary file (hidden .NAME.XXXXXX) behind.
set(NO_TEMP "test -z \"$(ls -A | grep '^[.]')\"")
# Numbers out of the one-line JSON reports (no ';' in these strings: CMake would split them).
set(GET_SUN_E "sed -n 's/.*\"kind\":\"sun\",[^}]*\"illuminance_lux\":\\([0-9.e+-]*\\).*/\\1/p' ok.json")
set(GET_LIGHTS_H "sed -n 's/.*\"horizontal_illuminance_lux\":{[^}]*\"lights\":\\([0-9.e+-]*\\).*/\\1/p' ok.json")
set(GET_RANGE_H "sed -n 's/.*\"horizontal_illuminance_lux\":\\([0-9.e+-]*\\),\"downward_illuminance_lux\".*/\\1/p'")
set(GET_EDN "sed -n 's/.*\"sun_direct_normal_lux\": \\([0-9.e+-]*\\).*/\\1/p' ok.t.json")

cli_test(sun-extract.help RC 0 CMD "${X} --help" STDOUT "Usage:.*--lights-out.*--peak-factor.*--max-lights")
cli_test(sun-extract.version RC 0 CMD "${X} --version" STDOUT "^${X} ${PROJECT_VERSION}\n$")

# Exit codes (docs/conventions.md), each leaving nothing behind.
cli_test(sun-extract.no-input RC 64 CMD "${X}" STDERR "input is required")
cli_test(sun-extract.missing-input RC 66 CMD "${X} nope.exr -o c.exr --lights-out l.json"
  STDERR "\"nope.exr\": No such file" CHECK "${NO_LEFTOVERS}")
cli_test(sun-extract.corrupt-input RC 65 SETUP "echo garbage > in.hdr" CMD "${X} in.hdr -o c.exr --lights-out l.json"
  STDERR "\"in.hdr\": not a readable image" CHECK "${NO_LEFTOVERS}")
cli_test(sun-extract.unwritable-output RC 73 CMD "${X} ${SAMPLE} -o nodir/c.exr"
  STDERR "\"nodir/c.exr\": cannot create output" CHECK "${NO_LEFTOVERS}")
# The lights' target fails before any work: the image's temporary file is removed too.
cli_test(sun-extract.unwritable-lights RC 73 CMD "${X} ${SAMPLE} -o c.exr --lights-out nodir/l.json"
  STDERR "\"nodir/l.json\": cannot create output" CHECK "${NO_LEFTOVERS}")
cli_test(sun-extract.peak-factor-and-nits RC 64 CMD "${X} ${SAMPLE} --peak-factor 10 --peak-nits 1e6"
  STDERR "--peak-factor excludes --peak-nits")
cli_test(sun-extract.min-factor-and-nits RC 64 CMD "${X} ${SAMPLE} --min-factor 3 --min-nits 1e4"
  STDERR "--min-factor excludes --min-nits")
cli_test(sun-extract.radius-and-formula RC 64 CMD "${X} ${SAMPLE} --radius-deg 2 --radius-max-deg 4" STDERR "excludes")
cli_test(sun-extract.both-to-stdout RC 64 CMD "${X} ${SAMPLE} -o - --lights-out -"
  STDERR "only one of -o, --lights-out and --qa-tsv can use standard output" CHECK "${NO_LEFTOVERS}")
cli_test(sun-extract.qa-and-lights-to-stdout RC 64 CMD "${X} ${SAMPLE} --qa-tsv - --lights-out -"
  STDERR "only one of -o, --lights-out and --qa-tsv can use standard output" CHECK "${NO_LEFTOVERS}")
# --qa-tsv: probe-range --tsv's lines from the extraction's own read, the same bytes; for an
# input that cannot be read, the error row (and nothing else written); an unwritable target
# fails first (73), leaving nothing.
cli_test(sun-extract.qa-tsv RC 0
  CMD "${X} -q ${SAMPLE} -o ok.exr --lights-out ok.json --qa-tsv qa.tsv && probe-range -q --tsv ${SAMPLE} > range.tsv"
  CHECK "cmp qa.tsv range.tsv && test -s ok.exr && test -s ok.json && grep -q '	1:[0-9.]*	sunny	' qa.tsv && ${NO_TEMP}")
cli_test(sun-extract.qa-tsv-stdout RC 0 CMD "${X} -q ${SAMPLE} --qa-tsv -"
  STDOUT "^file	layout	size	nits_rule.*
[^
]*rooitou_park_1k.hdr	latlong	1024x512	default-179	.*	sunny	-
$")
cli_test(sun-extract.qa-tsv-corrupt-input RC 65 SETUP "echo garbage > in.hdr"
  CMD "${X} in.hdr -o c.exr --lights-out l.json --qa-tsv ok-qa.tsv"
  STDERR "\"in.hdr\": not a readable image"
  CHECK "probe-range -q --tsv in.hdr > ok-range.tsv 2> /dev/null
         cmp ok-qa.tsv ok-range.tsv && grep -q '^in.hdr	-	.*	error	' ok-qa.tsv && ${NO_LEFTOVERS}")
cli_test(sun-extract.qa-tsv-unwritable RC 73 CMD "${X} ${SAMPLE} -o c.exr --qa-tsv nodir/qa.tsv"
  STDERR "\"nodir/qa.tsv\": cannot create output" CHECK "${NO_LEFTOVERS}")
cli_test(sun-extract.min-above-peak RC 64 CMD "${X} ${SAMPLE} --min-factor 30" STDERR "--min-factor must be below --peak-factor")
cli_test(sun-extract.min-nits-above-peak-nits RC 64 CMD "${X} ${SAMPLE} --peak-nits 1e5 --min-nits 2e5"
  STDERR "--min-nits must be below --peak-nits")
cli_test(sun-extract.bad-radius RC 64 CMD "${X} ${SAMPLE} --radius-deg 0" STDERR "--radius-deg")
cli_test(sun-extract.negative-min-lux RC 64 CMD "${X} ${SAMPLE} --min-illuminance-lux -1" STDERR "--min-illuminance-lux")
cli_test(sun-extract.output-is-input RC 64 SETUP "cp ${SAMPLE} in.hdr" CMD "${X} in.hdr -o in.hdr"
  STDERR "\"in.hdr\": output is the input" CHECK "cmp in.hdr ${SAMPLE} && ${NO_LEFTOVERS}")

# Outputs: the cut EXR carries the lights document (probe:lights) and the probe's metadata; the
# lights file is probe-lights/1 with the sun (the sample shows one at 10°, MANIFEST.tsv).
cli_test(sun-extract.outputs RC 0 CMD "${X} ${SAMPLE} -o ok.exr --lights-out ok.json"
  STDOUT "rooitou_park_1k.hdr \\(latlong 1024x512, 179 cd/m² per unit: default-179.*\n  1 light of 1 sources found:\n  1\\. sun: azimuth 35\\.9[0-9]*° .*elevation 10\\.5[0-9]*°.*horizontal illuminance: original 354\\.[0-9]* lx = cut sky .* \\+ lights .*sun : sky horizontal illuminance 1 : "
  CHECK "test -s ok.exr && grep -q -a 'probe-lights/1' ok.exr && grep -q -a 'probe:nitsPerUnit' ok.exr && grep -q '\"format\": \"probe-lights/1\"' ok.json && grep -q '\"kind\": \"sun\"' ok.json && grep -q '\"tool\": \"probe-sun-extract\"' ok.json && ${NO_TEMP}")
# The cut map, read back, has its nits-per-unit from the file and no sun left.
cli_test(sun-extract.cut-has-no-sun RC 0
  CMD "${X} -q ${SAMPLE} -o ok.exr && ${X} --json ok.exr > ok.json && cat ok.json"
  STDOUT "\"nits_rule\":\"file-probe:nitsPerUnit\""
  CHECK "! grep -q '\"kind\":\"sun\"' ok.json")
cli_test(sun-extract.json RC 0 CMD "${X} --json ${SAMPLE}"
  STDOUT "^{\"file\":\"[^\"]*rooitou_park_1k.hdr\",\"output\":\"\",\"lights_out\":\"\",\"output_write\":\"none\",\"output_write_reason\":\"\",\"output_compression\":\"\",\"layout\":\"latlong\",\"width\":1024,\"height\":512,\"nits_per_unit\":179\\.0,\"nits_rule\":\"default-179\",.*\"clipped\":false,\"sources_found\":[0-9]+,\"sources_policy\":\"compact\",\"lights\":\\[{\"kind\":\"sun\",\"azimuth_deg\":35\\.9[0-9]*,\"elevation_deg\":10\\.5[0-9]*,\"illuminance_lux\":[0-9.e+]+,\"horizontal_illuminance_lux\":[0-9.e+]+,\"pixels\":[0-9]+,\"angular_radius_deg\":[0-9.e+]+,\"spread_deg\":[0-9.e+]+,\"peak_nits\":[0-9.e+]+,\"saturated\":false,\"saturation\":\"\",\"kind_reason\":\"[^\"]+\",\"compass_azimuth_deg\":35\\.9[0-9]*}\\],\"horizontal_illuminance_lux\":{\"original\":354\\.[0-9]*,\"sky\":[0-9.e+]+,\"lights\":[0-9.e+]+,\"total\":354\\.[0-9]*},\"sun_sky_ratio\":[0-9.e+]+,\"segments\":\\[{\"azimuth_deg\":\\[-180\\.0,-135\\.0\\],\"elevation_deg\":\\[0\\.0,45\\.0\\],\"mean_nits\":[^\n]*}\\]}\n$")
# Orientation turns the compass azimuth only.
cli_test(sun-extract.orientation RC 0 CMD "${X} --json --orientation 100 ${SAMPLE}"
  STDOUT "\"orientation_deg\":100\\.0.*\"azimuth_deg\":35\\.9[0-9]*,.*\"compass_azimuth_deg\":135\\.9")
# Standard streams: the image or the lights on stdout, the summary then on stderr.
cli_test(sun-extract.image-to-stdout RC 0 CMD "${X} ${SAMPLE} -o - > ok.exr"
  STDERR "1 light of 1 sources found"
  CHECK "head -c 4 ok.exr | od -An -tx1 | grep -q '76 2f 31 01' && grep -q -a 'probe-lights/1' ok.exr")
cli_test(sun-extract.lights-to-stdout RC 0 CMD "${X} ${SAMPLE} --lights-out -"
  STDOUT "^{\n  \"format\": \"probe-lights/1\",.*\"kind\": \"sun\"" STDERR "1 light of 1 sources found")
cli_test(sun-extract.json-with-lights-on-stdout RC 0 CMD "${X} ${SAMPLE} --lights-out - --json"
  STDOUT "^{\n  \"format\": \"probe-lights/1\"" STDERR "^{\"file\":[^\n]*\"kind\":\"sun\"")
cli_test(sun-extract.stdin RC 0 CMD "cat ${SAMPLE} | ${X} --json -" STDOUT "^{\"file\":\"-\",.*\"kind\":\"sun\"")
cli_test(sun-extract.max-lights-0 RC 0 CMD "${X} --max-lights 0 ${SAMPLE}" STDOUT "no light: 1 source found, all left in the map")

# probe-sky round trips, against the truth probe-sky writes (1k, float, map azimuth = compass at
# orientation 0). Why the tolerances: the required ones — direction within a quarter pixel (0.088°
# at 1k), illuminance within 0.5 % of E_dn, energy conserved within 0.1 %.
set(SKY_1K "probe-sky -q --width 1024 --float --truth ok.t.json -o in.exr")
cli_test(sun-extract.sky-round-trip RC 0
  CMD "${SKY_1K} --model cie:11 --sun-elevation 40 --sun-azimuth 123 && ${X} --json in.exr > ok.json"
  CHECK "${SUN_AT} ok.json 123 40 0.088 && ${REL} $(${GET_SUN_E}) $(${GET_EDN}) 0.005")
cli_test(sun-extract.sky-low-sun-on-the-seam RC 0
  CMD "${SKY_1K} --model cie:8 --ies-sky clear --sun-elevation 6 --sun-azimuth 180 && ${X} --json in.exr > ok.json"
  CHECK "${SUN_AT} ok.json 180 6 0.088 && ${REL} $(${GET_SUN_E}) $(${GET_EDN}) 0.005 && grep -q '\"sources_found\":1,' ok.json")
# Energy through the files: probe-range of the cut map + the lights = probe-range of the input.
cli_test(sun-extract.energy-through-files RC 0
  CMD "${SKY_1K} --model cie:13 --sun-elevation 25 --sun-azimuth -60 && ${X} --json in.exr -o ok.exr > ok.json && probe-range --json in.exr > ok.a.json && probe-range --json ok.exr > ok.b.json"
  CHECK "${REL} $(awk -v a=$(${GET_RANGE_H} ok.b.json) -v b=$(${GET_LIGHTS_H}) 'BEGIN{print a + b}') $(${GET_RANGE_H} ok.a.json) 0.001")
# How the cut map is written (man page, EXR OUTPUT). Regression: every DWAB input (Blender's
# default) was refused with "cannot decode EXR chunk 0" (exit 65). A lossy input is written
# whole, in zip, and its cut map still balances the lights (0.1 %, as above). Why the clip: dwab
# keeps R, G, B as half, and a sun above 65504 would not survive it.
set(SKY_DWAB "probe-sky -q --width 512 --model cie:12 --sun-elevation 35 --clip 20000 -o ok.sky.exr && probe-convert -q ok.sky.exr --compression dwab -o in.exr")
cli_test(sun-extract.lossy-input-written-whole RC 0
  CMD "${SKY_DWAB} && ${X} --json in.exr -o ok.exr > ok.json && probe-range --json in.exr > ok.a.json && probe-range --json ok.exr > ok.b.json"
  CHECK "grep -q '\"output_write\":\"whole\",\"output_write_reason\":\"the input.s dwab compression is lossy for its half channels[^\"]*\",\"output_compression\":\"zip\"' ok.json && grep -q '\"compression\":\"zip\"' ok.b.json && ${REL} $(awk -v a=$(${GET_RANGE_H} ok.b.json) -v b=$(${GET_LIGHTS_H}) 'BEGIN{print a + b}') $(${GET_RANGE_H} ok.a.json) 0.001")
cli_test(sun-extract.lossy-compression-asked RC 0
  CMD "${SKY_DWAB} && ${X} -v --json in.exr --compression dwab -o ok.exr"
  STDOUT "\"output_write\":\"whole\",\"output_write_reason\":\"--compression\",\"output_compression\":\"dwab\""
  STDERR "the whole image written [(]--compression[)]")
cli_test(sun-extract.lossless-input-patched RC 0
  CMD "${SKY_DWAB} && probe-convert -q in.exr --compression piz -o in.piz.exr && ${X} -v --json in.piz.exr -o ok.exr"
  STDOUT "\"output_write\":\"patched\",\"output_write_reason\":\"\",\"output_compression\":\"piz\""
  STDERR "only those with cut pixels re-encoded")
cli_test(sun-extract.tiled-input-written-whole RC 0
  CMD "${SKY_DWAB} && oiiotool in.exr --tile 64 64 --compression piz -o in.tiled.exr && ${X} --json in.tiled.exr -o ok.exr"
  STDOUT "\"output_write\":\"whole\",\"output_write_reason\":\"the input is tiled, not scanline\",\"output_compression\":\"piz\"")
# An .hdr input written as .hdr: its scanlines copied but those with cut pixels, so the cut map
# holds exactly the pixels of a whole write (probe-convert to float EXR, then compared).
cli_test(sun-extract.hdr-output-patched RC 0
  CMD "${X} -v --json ${SAMPLE} -o ok.hdr"
  STDOUT "\"output_write\":\"patched\",\"output_write_reason\":\"\",\"output_compression\":\"\""
  STDERR "the input's scanlines copied, only those with cut pixels re-encoded"
  CHECK "${X} -q ${SAMPLE} -o ok.whole.pfm > /dev/null && probe-convert -q ok.hdr -o ok.a.pfm && probe-convert -q ok.whole.pfm -o ok.b.hdr && probe-convert -q ok.b.hdr -o ok.b.pfm && cmp ok.a.pfm ok.b.pfm")
cli_test(sun-extract.exr-to-hdr-output-whole RC 0
  CMD "${SKY_DWAB} && ${X} -v --json in.exr -o ok.hdr"
  STDOUT "\"output_write\":\"whole\",\"output_write_reason\":\"the input is not RGBE\",\"output_compression\":\"\""
  STDERR "the whole image written \\(the input is not RGBE\\)")
# Another layout, straight from probe-sky: the sun at a cube corner, seen by three faces (faces
# of 256: a quarter pixel is 0.088° at a face's centre, less at its corners).
cli_test(sun-extract.sky-cube-corner RC 0
  CMD "${SKY_1K} --to cube-vcross --sun-elevation 35.2644 --sun-azimuth 45 && ${X} --json in.exr > ok.json"
  CHECK "${SUN_AT} ok.json 45 35.2644 0.088 && ${REL} $(${GET_SUN_E}) $(${GET_EDN}) 0.005 && grep -q '\"layout\":\"cube-vcross\"' ok.json")
cli_test(sun-extract.sky-clipped-sun RC 0
  CMD "${SKY_1K} --sun-elevation 35 --clip 1e5 && ${X} --json in.exr"
  STDOUT "\"clipped\":true,.*\"kind\":\"sun\",[^}]*\"saturated\":true")
# A sun 5× under-exposed and clipped at only ~30× its sky (the demo's damaged sky) is still the
# sun: saturation waives the contrast and prominence tests, since the camera did not keep its
# brightness.
cli_test(sun-extract.sky-dim-clipped-sun RC 0
  CMD "${SKY_1K} --sun-elevation 35 --sun-scale 0.2 --clip 2000 && ${X} --json in.exr"
  STDOUT "\"clipped\":true,.*\"kind\":\"sun\",[^}]*\"saturated\":true")
# No source above the thresholds is a normal result: exit 0, no lights.
cli_test(sun-extract.uniform-sky RC 0
  CMD "probe-sky -q --width 512 --model cie-custom:0,-1,0,-1,0 --no-sun --sun-elevation 40 -o in.exr && ${X} in.exr --lights-out ok.json"
  STDOUT "no source above the thresholds\n" CHECK "grep -q '\"lights\": \\[\\]' ok.json")
foreach(type 1 3 5)
  cli_test(sun-extract.overcast-cie-${type} RC 0
    CMD "probe-sky -q --width 512 --model cie:${type} --no-sun --noise 0.02 --sun-elevation 30 -o in.exr && ${X} --json in.exr > ok.json"
    CHECK "! grep -q '\"kind\":\"sun\"' ok.json")
endforeach()

# The real probes, after MANIFEST.tsv: where its sun_visible column starts with "yes", a light
# of kind sun within 1° (the required bound) of the brightest pixel probe-range finds (the cube
# strip is turned into lat-long for that: its pixel centres are not the lat-long formula); where
# it starts with "no", no light of kind sun. Not vendored: without them, no tests (a package build).
set(MANIFEST ${SHARED}/probes/MANIFEST.tsv)
if(EXISTS ${MANIFEST})
  file(READ ${MANIFEST} text)
  string(REPLACE ";" "," text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  foreach(line ${lines})
    if(NOT line MATCHES "^([^\t]+)\t[^\t]*\t[^\t]*\t[^\t]*\t[^\t]*\t([^\t]*)\t[^\t]*\t([^\t]*)\t")
      continue()
    endif()
    set(file ${CMAKE_MATCH_1})
    set(layout ${CMAKE_MATCH_2})
    set(visible ${CMAKE_MATCH_3})
    set(p ${SHARED}/probes/${file})
    get_filename_component(n ${file} NAME_WE)
    if(visible MATCHES "^yes")
      if(layout MATCHES "^cube")
        set(peak "probe-convert -q ${p} --to latlong --width 1024 -o ok.ll.exr && probe-range -q --json ok.ll.exr > ok.r.json")
      else()
        set(peak "probe-range -q --json ${p} > ok.r.json")
      endif()
      cli_test(sun-extract.probe-sun.${n} RC 0 CMD "${X} -q --json ${p} > ok.json && ${peak}"
        CHECK "${SUN_AT} ok.json peak ok.r.json 1")
    elseif(visible MATCHES "^no")
      cli_test(sun-extract.probe-no-sun.${n} RC 0 CMD "${X} -q ${p} > ok.txt && cat ok.txt"
        STDOUT "(no source above the thresholds|no light: [0-9]+ sources? found|bright-source)"
        CHECK "! grep -q '[.] sun:' ok.txt")
    endif()
  endforeach()
endif()
