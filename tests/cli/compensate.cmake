# probe-compensate: exit codes, the decision of --mode auto with its reasons (a
# correctly exposed sun left alone, an under-exposed or clipped one compensated, a lamp and the
# interior probes refused), the acceptance numbers measured from the files alone, the
# round trips through probe-sky's truth, baking, and the pipelines of the man page.
set(X probe-compensate)
set(REL "sh ${CMAKE_CURRENT_SOURCE_DIR}/rel.sh")
set(LSUN "sh ${CMAKE_CURRENT_SOURCE_DIR}/lights_sun.sh")
# probe-range's horizontal illuminance (lx) out of its one-line JSON, and probe-sky's E_dn.
set(C_RANGE_H "sed -n 's/.*\"horizontal_illuminance_lux\":\\([0-9.e+-]*\\),\"downward_illuminance_lux\".*/\\1/p'")
set(C_EDN "sed -n 's/.*\"sun_direct_normal_lux\": \\([0-9.e+-]*\\).*/\\1/p' ok.t.json")
set(C_NO_TEMP "test -z \"$(ls -A | grep '^[.]')\"")
# A cut map and its lights: a 512 clear sky with the IES sun at 35°, under-exposed ×1/5.
set(C_SKY "probe-sky -q --width 512 --truth ok.t.json -o in.exr")
set(C_CUT "probe-sun-extract -q in.exr -o in.cut.exr --lights-out in.l.json > /dev/null")
set(C_SETUP "${C_SKY} --sun-elevation 35 --sun-azimuth 30 --sun-scale 0.2 > /dev/null && ${C_CUT}")

cli_test(compensate.help RC 0 CMD "${X} --help"
  STDOUT "Usage:.*--lights .*--lights-out.*--ratio .*--ratio-model.*--mode.*--light .*--auto-below.*--day-of-year.*--bake.*--output.*--disk-radius-deg")
cli_test(compensate.version RC 0 CMD "${X} --version" STDOUT "^${X} ${PROJECT_VERSION}\n$")

# Exit codes (docs/conventions.md), each leaving nothing behind.
cli_test(compensate.no-input RC 64 CMD "${X}" STDERR "input is required")
cli_test(compensate.missing-lights RC 66 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --lights nope.json --lights-out ok.json"
  STDERR "\"nope.json\": No such file" CHECK "${NO_LEFTOVERS}")
cli_test(compensate.corrupt-lights RC 65 SETUP "${C_SETUP} && echo garbage > in.bad.json"
  CMD "${X} in.cut.exr --lights in.bad.json --lights-out ok.json" STDERR "\"in.bad.json\": not a lights JSON document"
  CHECK "${NO_LEFTOVERS}")
cli_test(compensate.not-a-lights-document RC 65 SETUP "${C_SETUP} && echo '{\"format\": \"x\"}' > in.bad.json"
  CMD "${X} in.cut.exr --lights in.bad.json" STDERR "\"in.bad.json\": not a lights document")
cli_test(compensate.missing-map RC 66 SETUP "${C_SETUP}" CMD "${X} nope.exr --lights in.l.json" STDERR "\"nope.exr\": No such file")
# The lights of another probe: another size, or the same size and another sky.
cli_test(compensate.lights-of-another-size RC 65
  SETUP "${C_SETUP} && probe-sky -q --width 256 --sun-elevation 35 -o in.b.exr > /dev/null && probe-sun-extract -q in.b.exr --lights-out in.b.json > /dev/null"
  CMD "${X} in.cut.exr --lights in.b.json --lights-out ok.json"
  STDERR "\"in.b.json\": the lights describe a latlong 256x128 probe, but \"in.cut.exr\" is latlong 512x256: the lights of another probe"
  CHECK "${NO_LEFTOVERS}")
cli_test(compensate.lights-of-another-sky RC 65
  SETUP "${C_SETUP} && probe-sky -q --width 512 --sun-elevation 60 -o in.b.exr > /dev/null && probe-sun-extract -q in.b.exr --lights-out in.b.json > /dev/null"
  CMD "${X} in.cut.exr --lights in.b.json" STDERR "\"in.b.json\": the lights document's sky is .* lx horizontal, but \"in.cut.exr\" gives .*: the lights of another probe")
cli_test(compensate.probe-before-the-cut RC 65 SETUP "${C_SETUP}" CMD "${X} in.exr --lights in.l.json"
  STDERR "\"in.exr\": its sky .* is the lights document's sky plus its lights: this is the probe before the cut")
cli_test(compensate.no-lights RC 64 SETUP "${C_SETUP}" CMD "${X} in.exr"
  STDERR "\"in.exr\": no lights: give --lights FILE, or a cut map that carries its lights")
cli_test(compensate.unwritable-output RC 73 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --lights-out ok.json --bake -o nodir/b.exr"
  STDERR "\"nodir/b.exr\": cannot create output" CHECK "${NO_LEFTOVERS} && test ! -e ok.json")
# The lights' target fails before any work: the image's temporary file is removed too.
cli_test(compensate.unwritable-lights RC 73 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --bake -o ok.exr --lights-out nodir/l.json"
  STDERR "\"nodir/l.json\": cannot create output" CHECK "${NO_LEFTOVERS} && test ! -e ok.exr")
cli_test(compensate.ratio-and-model RC 64 CMD "${X} in.exr --ratio 4 --ratio-model ies-clear" STDERR "--ratio excludes --ratio-model")
cli_test(compensate.bake-without-output RC 64 CMD "${X} in.exr --bake" STDERR "--bake requires --output")
cli_test(compensate.output-without-bake RC 64 CMD "${X} in.exr -o b.exr" STDERR "--output requires --bake")
cli_test(compensate.disk-radius-without-bake RC 64 CMD "${X} in.exr --disk-radius-deg 1" STDERR "--disk-radius-deg requires --bake")
cli_test(compensate.cie-model RC 64 CMD "${X} in.exr --ratio-model cie:12"
  STDERR "--ratio-model cie:12: CIE skies .* without an absolute sun, so they give no sun : sky ratio. use ies-clear")
cli_test(compensate.overcast-model RC 64 CMD "${X} in.exr --ratio-model ies-overcast" STDERR "an overcast sky has no direct sun")
cli_test(compensate.bad-mode RC 64 CMD "${X} in.exr --mode maybe" STDERR "--mode maybe: one of auto, force, off")
cli_test(compensate.bad-ratio RC 64 CMD "${X} in.exr --ratio -1" STDERR "--ratio must be a positive number")
cli_test(compensate.auto-below-with-force RC 64 CMD "${X} in.exr --mode force --auto-below 0.3" STDERR "--auto-below is the test of --mode auto")
cli_test(compensate.both-from-stdin RC 64 CMD "${X} - --lights -" STDERR "cannot both come from standard input")
cli_test(compensate.both-to-stdout RC 64 CMD "${X} in.exr --lights-out - --bake -o -" STDERR "cannot both use standard output")
cli_test(compensate.output-is-input RC 64 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --bake -o in.cut.exr"
  STDERR "\"in.cut.exr\": output is the input")
cli_test(compensate.light-out-of-range RC 64 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --light 3"
  STDERR "--light 3: the lights document has 1 light")
# --mode force with no sun: an error naming what there is, not a guess.
cli_test(compensate.force-without-sun RC 65
  SETUP "${C_SKY} --no-sun --sun-elevation 30 > /dev/null && ${C_CUT}" CMD "${X} in.cut.exr --lights in.l.json --mode force --lights-out ok.json"
  STDERR "\"in.l.json\": --mode force: the lights document has no lights. name the light to compensate with --light N"
  CHECK "${NO_LEFTOVERS}")

# The required accuracy: with --ratio 4 the sun : sky horizontal ratio is 4.000 ± 0.1 %,
# measured from the files alone: probe-range on the cut map, the sun of the lights JSON.
foreach(alt 20 35 60)
  cli_test(compensate.ratio-4-from-files-${alt} RC 0
    CMD "${C_SKY} --sun-elevation ${alt} --sun-scale 0.2 > /dev/null && ${C_CUT} && ${X} in.cut.exr --lights in.l.json --ratio 4 --lights-out ok.json > /dev/null && probe-range --json in.cut.exr > ok.r.json"
    CHECK "${REL} $(awk -v a=$(${LSUN} horizontal ok.json) -v b=$(${C_RANGE_H} ok.r.json) 'BEGIN{print a / b}') 4 0.001 && ${C_NO_TEMP}")
endforeach()

# Round trips (as required): IES clear skies at 10°–80° with the sun under-exposed ×1/5 or
# clipped at a camera maximum (1e5 pixel units: 1.8e7 cd/m², where the disk has ~1e9) →
# extract → compensate with the matching model (the default, ies-clear): the sun's
# illuminance within the required 2 % of probe-sky's E_dn. 2 % also bounds the extraction's
# quarter-pixel direction at 10°, where the ratio changes by 17 % a degree.
foreach(alt 10 20 35 50 65 80)
  foreach(defect scale clip)
    if(defect STREQUAL scale)
      set(d "--sun-scale 0.2")
      set(why "ratio [0-9.]+ < 0.5 × the ies-clear ratio")
    else()
      set(d "--clip 1e5")
      set(why "saturated \\(clipped in the capture\\), ratio [0-9.]+ < the ies-clear ratio")
    endif()
    cli_test(compensate.round-trip-${alt}-${defect} RC 0
      CMD "probe-sky -q --width 1024 --truth ok.t.json --sun-elevation ${alt} --sun-azimuth 70 ${d} -o in.exr > /dev/null && ${C_CUT} && ${X} in.cut.exr --lights in.l.json --lights-out ok.json"
      STDOUT "\n  compensated: the sun is under-estimated \\(${why} [0-9.]+ at [0-9.]+°\\)\n  sun ×"
      CHECK "${REL} $(${LSUN} normal ok.json) $(${C_EDN}) 0.02")
  endforeach()
endforeach()

# --mode auto leaves a correctly exposed sun alone (the lights are written unchanged but for
# the history) ...
cli_test(compensate.auto-leaves-a-good-sun RC 0
  CMD "${C_SKY} --sun-elevation 35 > /dev/null && ${C_CUT} && ${X} in.cut.exr --lights in.l.json --lights-out ok.json"
  STDOUT "\n    no   under-estimated: ratio 4\\.0[0-9]* ≥ .*the ies-clear ratio 4\\.0[0-9]* at 3[45]\\.[0-9]°, not saturated\n.*\n  left-alone: the sun is not under-estimated"
  CHECK "test $(${LSUN} normal ok.json) = $(${LSUN} normal in.l.json) && grep -q '\"decision\": \"left-alone\"' ok.json")
# ... and so does it a real one (the sample: 1.41 × its sky at 10.5°, above the clear sky's 1.03).
cli_test(compensate.auto-leaves-the-sample RC 0
  CMD "probe-sun-extract -q ${SAMPLE} -o in.cut.exr --lights-out in.l.json > /dev/null && ${X} in.cut.exr --lights in.l.json"
  STDOUT "daylight: not checked: the probe is not calibrated \\(default-179\\).*\n  left-alone: the sun is not under-estimated \\(ratio 1\\.4[0-9]* ≥ the ies-clear ratio 1\\.0[0-9]* at 10\\.5°, not saturated\\)")
# A lamp in a calibrated room (300 lx of sky, a warm compact 300 lx light that the extraction
# takes for the sun, far below the clear-sky ratio): refused for the sky, not for the ratio.
cli_test(compensate.auto-refuses-a-lamp RC 0
  CMD "${C_SKY} --model cie-overcast --sky-illuminance 300 --sun-illuminance 300 --sun-diameter-deg 2 --sun-elevation 60 > /dev/null && ${C_CUT} && ${X} in.cut.exr --lights in.l.json --lights-out ok.json"
  STDOUT "light 1: sun,.*\n    yes  under-estimated: .*\n  refused: light 1 is not the sun \\(daylight: sky 300 lx horizontal < 1000 lx \\(file-probe:nitsPerUnit\\): not a daylight sky, a lamp-lit room\\)\n$"
  CHECK "test $(${LSUN} normal ok.json) = $(${LSUN} normal in.l.json)")
# The interior probes: their lights are bright sources (too blue, parts of larger areas), so
# there is no sun; force says so and stops. --all-sources: every source a light, as the paper's.
foreach(n studio_small_03_1k st_fagans_interior_1k)
  set(p ${SHARED}/probes/${n}.hdr)
  if(EXISTS ${p})
    cli_test(compensate.interior-${n} RC 0
      CMD "probe-sun-extract -q --all-sources ${p} -o in.cut.exr --lights-out in.l.json > /dev/null && ${X} in.cut.exr --lights in.l.json --lights-out ok.json"
      STDOUT "\n  no-sun: no light of kind sun among [0-9]+ \\(light 1: [^\n]+\\): nothing to compensate\n$"
      CHECK "grep -q '\"decision\": \"no-sun\"' ok.json")
    cli_test(compensate.interior-force-${n} RC 65
      CMD "probe-sun-extract -q --all-sources ${p} -o in.cut.exr --lights-out in.l.json > /dev/null && ${X} in.cut.exr --lights in.l.json --mode force"
      STDERR "\"in.l.json\": --mode force: no light of kind sun among [0-9]+ .*name the light to compensate with --light N")
  endif()
endforeach()

# --mode off reports and changes nothing; force lowers a sun above the target.
cli_test(compensate.mode-off RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --lights in.l.json --mode off --lights-out ok.json"
  STDOUT "\n  report-only: --mode off: auto would compensate: the sun is under-estimated"
  CHECK "test $(${LSUN} normal ok.json) = $(${LSUN} normal in.l.json) && grep -q '\"decision\": \"report-only\"' ok.json")
cli_test(compensate.force-lowers RC 0
  CMD "${C_SKY} --sun-elevation 35 > /dev/null && ${C_CUT} && ${X} in.cut.exr --lights in.l.json --mode force --ratio 2 --lights-out ok.json"
  STDOUT "\n  forced: --mode force: sun : sky 4\\.0[0-9]* set to the fixed ratio 2 \\(auto would not: the sun is not under-estimated"
  CHECK "${REL} $(${LSUN} horizontal ok.json) $(awk -v s=$(${LSUN} sky ok.json) 'BEGIN{printf \"%.17g\", 2 * s}') 1e-9")
# The other models and the day of year move the target (sun_sky_ratio.tsv at 35°: gensky 5.146
# radiometric = 5.273 in lux, partly cloudy 0.694; IES clear at J = 172: 3.91).
cli_test(compensate.model-gensky RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --ratio-model gensky-clear"
  STDOUT "target 5\\.2[0-9]* \\(gensky-clear at 3[45][.0-9]*°\\).*\n  compensated: ")
cli_test(compensate.model-partly-cloudy RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --ratio-model ies-partly-cloudy"
  STDOUT "target 0\\.69[0-9]* \\(ies-partly-cloudy at 3[45][.0-9]*°\\).*\n  left-alone: ")
cli_test(compensate.day-of-year RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --day-of-year 172"
  STDOUT "target 3\\.9[0-9]* \\(ies-clear at 3[45][.0-9]*°\\)")

# Outputs: the lights' history and the light's own record; --json; the map's own lights.
cli_test(compensate.history RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --lights in.l.json --lights-out ok.json > /dev/null"
  CHECK "grep -q '\"tool\": \"probe-sun-extract\"' ok.json && grep -q '\"tool\": \"probe-compensate\"' ok.json && grep -q '\"decision\": \"compensated\"' ok.json && grep -q '\"compensation\": {' ok.json && grep -q '\"checks\": \\[' ok.json && ${C_NO_TEMP}")
cli_test(compensate.json RC 0 SETUP "${C_SETUP}" CMD "${X} --json --orientation 100 in.cut.exr --lights in.l.json"
  STDOUT "^{\"file\":\"in.cut.exr\",\"lights\":\"in.l.json\",\"lights_out\":\"\",\"output\":\"\",\"layout\":\"latlong\",\"width\":512,\"height\":256,\"nits_per_unit\":179\\.0,\"nits_rule\":\"file-probe:nitsPerUnit\",.*\"orientation_deg\":100\\.0,\"mode\":\"auto\",\"light\":1,\"decision\":\"compensated\",\"reason\":\"[^\"]+\",\"is_sun\":true,\"under_estimated\":true,\"auto_would_compensate\":true,\"calibrated\":true,\"checks\":\\[{\"name\":\"kind\",\"passed\":true,.*\"ratio\":{\"source\":\"ies-clear\",\"target\":4\\.0[0-9]*},\"before\":{\"illuminance_lux\":[0-9.e+]+,\"horizontal_illuminance_lux\":[0-9.e+]+,\"sun_sky_ratio\":0\\.8[0-9]*},\"after\":{[^}]*\"sun_sky_ratio\":4\\.0[0-9]*},\"scale\":[0-9.]+,\"azimuth_deg\":(29\\.9|30\\.0)[0-9]*,\"compass_azimuth_deg\":(129\\.9|130\\.0)[0-9]*}\n$")
cli_test(compensate.lights-from-the-map RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr"
  STDOUT "^in.cut.exr \\(latlong 512x256, 179 cd/m² per unit: file-probe:nitsPerUnit\\) with in.cut.exr \\(probe:lights\\)\n.*\n  compensated: ")
cli_test(compensate.lights-to-stdout RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --lights-out -"
  STDOUT "^{\n  \"format\": \"probe-lights/1\",.*\"tool\": \"probe-compensate\"" STDERR "\n  compensated: ")

# Baking: the map gives the cut sky plus the compensated sun, carries the lights without the
# sun, and probe-sun-extract finds the compensated sun in it again (its own 0.5 %). Why 0.1 %
# at 1k: the disk's centroid is that of the pixel centres it covers, a fraction of a 0.18°
# pixel from the light (measured 1.4e-4 at 35°; 5e-4 at 12°).
cli_test(compensate.bake RC 0
  SETUP "probe-sky -q --width 1024 -o in.exr --sun-elevation 35 --sun-azimuth 30 --sun-scale 0.2 > /dev/null && ${C_CUT}"
  CMD "${X} in.cut.exr --lights in.l.json --lights-out ok.json --bake -o ok.exr && probe-range --json ok.exr > ok.b.json && probe-range --json in.cut.exr > ok.c.json && probe-sun-extract -q ok.exr --lights-out ok.x.json > /dev/null"
  STDOUT "\n  baked into ok.exr: disk of radius 0\\.2665°, 1\\.3[0-9]*e\\+09 cd/m², [0-9]+ px. the map now gives [0-9.]+ lx horizontal\n$"
  CHECK "${REL} $(${C_RANGE_H} ok.b.json) $(awk -v a=$(${C_RANGE_H} ok.c.json) -v b=$(${LSUN} horizontal ok.json) 'BEGIN{print a + b}') 0.001 && ${REL} $(${LSUN} normal ok.x.json) $(${LSUN} normal ok.json) 0.005 && grep -q -a 'probe-compensate' ok.exr && grep -q -a '\"baked\": true' ok.exr && grep -q '\"baked\": true' ok.json && ${C_NO_TEMP}")
# The document beside a baked map marks its sun baked, so a renderer given both does not count it
# twice. Regression: b.json listed the baked sun as a live light (133 klx rendered, 74 klx in the map).
cli_test(compensate.baked-sun-not-counted-twice RC 0 SETUP "${C_SETUP}"
  CMD "${X} -q in.cut.exr --lights in.l.json --lights-out ok.json --bake -o ok.exr && probe-range --json ok.exr > ok.r.json && probe-render-sphere ok.exr --lights ok.json --validate --json --validate-samples 20000"
  STDERR "\"ok.json\": a baked sun skipped \\(the map holds it\\)"
  STDOUT "\"overlapping_lights\":\\[\\]"
  CHECK "test \"$(jq '.horizontal_illuminance_lux.lights' ok.json)\" = 0 && ${REL} $(jq '.horizontal_illuminance_lux.total' ok.json) $(${C_RANGE_H} ok.r.json) 0.001")
cli_test(compensate.bake-no-sun RC 0 SETUP "${C_SKY} --no-sun --sun-elevation 30 > /dev/null && ${C_CUT}"
  CMD "${X} in.cut.exr --bake -o ok.exr" STDERR "\"ok.exr\": nothing baked \\(no sun: the lights document has no lights: nothing to compensate\\). the output is the cut map"
  STDOUT "\n  no-sun: the lights document has no lights: nothing to compensate\n  nothing baked")
cli_test(compensate.bake-to-stdout RC 0 SETUP "${C_SETUP}" CMD "${X} in.cut.exr --bake -o - > ok.exr"
  STDERR "\n  baked into -: " CHECK "head -c 4 ok.exr | od -An -tx1 | grep -q '76 2f 31 01'")

# The pipelines of the man page and the README.
# The README's, as written (2k, the sun on the seam): the message and the truth to 0.01 %.
cli_test(compensate.pipeline RC 0 SETUP "probe-sky --sun-elevation 35 --sun-scale 0.2 -o sky.exr --truth ok.t.json > /dev/null"
  CMD "probe-sun-extract sky.exr -o cut.exr --lights-out l.json > /dev/null && probe-compensate cut.exr --lights l.json --lights-out l2.json"
  STDOUT "\n  compensated: the sun is under-estimated \\(ratio 0\\.8095 < 0\\.5 × the ies-clear ratio 4\\.047 at 35\\.0°\\)\n"
  CHECK "grep -q '\"decision\": \"compensated\"' l2.json && ${REL} $(${LSUN} normal l2.json) $(${C_EDN}) 0.0001")
cli_test(compensate.pipe RC 0 SETUP "${C_SKY} --sun-elevation 35 --sun-scale 0.2 > /dev/null"
  CMD "probe-sun-extract -q in.exr -o cut.exr --lights-out - | probe-compensate -q cut.exr --lights - --lights-out l2.json"
  STDOUT "with -\n.*\n  compensated: " CHECK "${REL} $(${LSUN} normal l2.json) $(${C_EDN}) 0.02")
