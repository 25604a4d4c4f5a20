# probe-reconstruct: round trips through probe-sky's truth (reconstruct_roundtrip.sh:
# sun within 3 %, sky scale within 3 %, direction within 0.1°, time within 2 min, orientation within
# 0.2°), the derived inputs, the fits, the outputs, and inconsistent inputs as clear errors.
set(RC_ "probe-reconstruct")
set(RT "sh ${CMAKE_CURRENT_SOURCE_DIR}/reconstruct_roundtrip.sh ${TOOLS_DIR}")
# Bryansk (the paper's place; GeoNames coordinates) and Cairo (for a sun at 70°).
set(BRYANSK "53.27096 34.32143")
set(CAIRO "30.04 31.24")
# A sky with its sun at 40° due south, cut: the inconsistent-input tests' probe.
set(CUT40 "${TOOLS_DIR}/probe-sky -o s.exr --sun-elevation 40 --sun-azimuth 180 --width 512 > /dev/null && ${TOOLS_DIR}/probe-sun-extract s.exr -o c.exr --lights-out c.json > /dev/null")
set(RT_OK "round trip ok\n$")

cli_test(reconstruct.help RC 0 CMD "${RC_} --help" STDOUT "Usage:.*--sky-point.*--replace-sky")
cli_test(reconstruct.version RC 0 CMD "${RC_} --version" STDOUT "^${RC_} ${PROJECT_VERSION}\n$")
cli_test(reconstruct.no-input RC 64 CMD "${RC_}" STDERR "input is required")
cli_test(reconstruct.missing-input RC 66 CMD "${RC_} nope.exr --lat 53 --lon 34 --date 2005-06-21 -o o.exr"
  STDERR "\"nope.exr\": No such file" CHECK "${NO_LEFTOVERS}")

# Acceptance: CIE 12 sky with the IES clear sun, correct place and time, at 15.2°, 20.9°, 28.9°,
# 59.0° and 70.6° (Bryansk in June and October, Cairo in June), the sun clipped at a camera maximum,
# up to 40 % of the sky hidden (a 20° skyline of buildings 30–100 % of that height hides about 20 %
# of the samples, foliage 0.4 about 36 %: measured by the fit's outlier fractions).
cli_test(reconstruct.roundtrip-59-clipped-buildings RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie:12 --clip 1e5 --buildings-deg 20\" \"--time 2005-06-21T09:00:00Z --orientation 30\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.roundtrip-59-clipped-trees RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie:12 --clip 1e5 --trees 0.4\" \"--time 2005-06-21T09:00:00Z --orientation 30\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.roundtrip-21-buildings RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T04:00:00Z -50 179 \"--model cie:12 --clip 1e5 --buildings-deg 15\" \"--time 2005-06-21T04:00:00Z --orientation -50\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.roundtrip-29-october RC 0
  CMD "${RT} ${BRYANSK} 2005-10-05T08:00:00Z 0 179 \"--model cie:12 --clip 1e5\" \"--time 2005-10-05T08:00:00Z --orientation 0\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.roundtrip-70-cairo RC 0
  CMD "${RT} ${CAIRO} 2005-06-21T08:35:00Z 120 179 \"--model cie:12 --clip 1e5 --buildings-deg 20\" \"--time 2005-06-21T08:35:00Z --orientation 120\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.roundtrip-15-skyline RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T03:20:00Z -90 179 \"--model cie:12 --clip 1e5 --buildings-deg 10\" \"--time 2005-06-21T03:20:00Z --orientation -90\""
  STDOUT "${RT_OK}")
# The click's use: a probe 1 EV too bright is recalibrated to 179/2 cd/m² per unit.
cli_test(reconstruct.roundtrip-exposure RC 0
  CMD "${RT} ${CAIRO} 2005-06-21T08:00:00Z 0 89.5 \"--model cie:12 --exposure-ev 1 --clip 1e5\" \"--time 2005-06-21T08:00:00Z --orientation 0\""
  STDOUT "${RT_OK}")
# Derived inputs: the time from the sun's elevation (chosen by the azimuth, or --morning), the
# orientation from the sun's azimuth.
cli_test(reconstruct.derive-time-by-azimuth RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie:12\" \"--date 2005-06-21 --tz Europe/Moscow --orientation 30\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.derive-time-morning RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T04:00:00Z 30 179 \"--model cie:12\" \"--date 2005-06-21 --tz Europe/Moscow --morning\""
  STDOUT "${RT_OK}" CHECK "grep -q '\"derived\":\\[\"time 2005-06-21T0[34]:[0-9:.]*Z: derived from' rec.json")
cli_test(reconstruct.derive-orientation RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T04:00:00Z -50 179 \"--model cie:12 --clip 1e5\" \"--time 2005-06-21T04:00:00Z\""
  STDOUT "${RT_OK}" CHECK "grep -q '\"orientation_from\":\"derived from the extracted sun' rec.json")
# The named IES clear sky and the fits, all through the same truth.
cli_test(reconstruct.roundtrip-ies-clear RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie-clear --clip 1e5\" \"--time 2005-06-21T09:00:00Z --orientation 30 --sky ies-clear\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.roundtrip-fit-trees RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie:12 --clip 1e5 --trees 0.4\" \"--time 2005-06-21T09:00:00Z --orientation 30 --sky fit\""
  STDOUT "${RT_OK}" CHECK "grep -q '\"nearest_type\":12' rec.json")
cli_test(reconstruct.roundtrip-fit-type RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie:12 --buildings-deg 20\" \"--time 2005-06-21T09:00:00Z --orientation 30 --sky fit-type\""
  STDOUT "${RT_OK}" CHECK "grep -q '\"standard_type\":12' rec.json")

# Outputs: the paper's comparison, the lights and the probe's new nits per unit and history.
cli_test(reconstruct.report RC 0
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --afternoon -o o.exr --lights-out o.json"
  STDOUT "time: 2005-06-21T13:20:1[0-9.]*Z from derived from the extracted sun's elevation.*orientation: 75\\.2[0-9]*.+ from derived.*sun illuminance: [0-9.]+ lx from the map -> [0-9.]+ lx reconstructed"
  CHECK "grep -q '\"tool\": \"probe-reconstruct\"' o.json && grep -q '\"map_illuminance_lux\"' o.json && grep -q '\"nits_rule\": \"probe-reconstruct cie:12\"' o.json")
cli_test(reconstruct.replace-sky-all RC 0
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --replace-sky all --json -o o.exr"
  STDOUT "\"replace_sky\":\"all\",\"replaced_pixels\":[1-9][0-9]*,")
cli_test(reconstruct.sky-point RC 0
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --sky-point 90,45 --json"
  STDOUT "\"calibration\":{\"from\":\"--sky-point\",[^}]*\"azimuth_deg\":(89|90)\\.[0-9]+,\"elevation_deg\":(44|45)\\.[0-9]+")

# Inconsistent inputs: clear errors (exit 64 for what the user must add, 65 for contradictions).
cli_test(reconstruct.two-times RC 64
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21"
  STDERR "stands at 39\\.9[0-9] degrees twice on 2005-06-21.*--morning, --afternoon or --orientation\n  2005-06-21T06:08:[0-9.]+Z \\(morning.*\n  2005-06-21T13:20:[0-9.]+Z \\(afternoon")
cli_test(reconstruct.sun-below-horizon RC 65
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --time 2005-06-21T23:00:00Z"
  STDERR "the sun is below the horizon at 2005-06-21T23:00:00Z.*wrong place, time or zone")
cli_test(reconstruct.wrong-hemisphere RC 65
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat -53.27 --lon 34.32 --time 2005-06-21T09:00:00Z"
  STDERR "degrees from the extracted one, from which the orientation was derived: wrong place, time or orientation")
# Time and orientation given, the extracted sun 65° away: it is another light (or the orientation
# is wrong, which the warning says); the sun goes where the solar position puts it.
cli_test(reconstruct.extracted-far-from-the-solar-position RC 0
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --time 2005-06-21T09:00:00Z --orientation 90 --json --lights-out o.json"
  STDOUT "\"placement\":\"extracted-not-the-sun\""
  STDERR "65\\.[0-9]+ degrees from the extracted one, which stays a bright source: a new sun is placed by the solar position"
  CHECK "test $(jq '[.lights[] | select(.kind == \"sun\")] | length' o.json) = 1 && test $(jq '[.lights[] | select(.kind == \"bright-source\")] | length' o.json) = 1 && jq -e '.lights[] | select(.kind == \"sun\") | .angular_radius_deg > 0.26 and .angular_radius_deg < 0.27' o.json")
# No sun extracted (all left in the map), place, time and orientation given: the sun is placed by
# the solar position and given the model's illuminance, within the round trip's bounds.
cli_test(reconstruct.roundtrip-no-extracted-sun RC 0
  CMD "${RT} ${BRYANSK} 2005-06-21T09:00:00Z 30 179 \"--model cie:12\" \"--time 2005-06-21T09:00:00Z --orientation 30\" \"--max-lights 0\""
  STDOUT "${RT_OK}")
cli_test(reconstruct.no-extracted-sun-text RC 0
  CMD "${CUT40} && ${TOOLS_DIR}/probe-sun-extract -q --max-lights 0 s.exr -o c0.exr --lights-out c0.json > /dev/null && ${RC_} c0.exr --lights c0.json --lat 53.27 --lon 34.32 --time 2005-06-21T09:00:00Z --orientation 0"
  STDOUT "no sun was extracted: placed by the solar position
")
# Without an extracted sun nothing can be derived: the time and orientation must be given (the
# probe holds no sun to derive them from: a data error, as for any probe without what a rule needs).
cli_test(reconstruct.no-extracted-sun-needs-time RC 65
  CMD "${CUT40} && ${TOOLS_DIR}/probe-sun-extract -q --max-lights 0 s.exr -o c0.exr --lights-out c0.json > /dev/null && ${RC_} c0.exr --lights c0.json --lat 53.27 --lon 34.32 --date 2005-06-21 -o o.exr"
  STDERR "\"c0.exr\": no extracted sun to derive the time of day from: give --time" CHECK "test ! -e o.exr")
cli_test(reconstruct.no-extracted-sun-needs-orientation RC 65
  CMD "${CUT40} && ${TOOLS_DIR}/probe-sun-extract -q --max-lights 0 s.exr -o c0.exr --lights-out c0.json > /dev/null && ${RC_} c0.exr --lights c0.json --lat 53.27 --lon 34.32 --time 2005-06-21T09:00:00Z"
  STDERR "no extracted sun to derive the orientation from: give --orientation DEG")
cli_test(reconstruct.never-that-high RC 65
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-12-21"
  STDERR "the sun never reaches the extracted sun's elevation 39\\.9[0-9] degrees")
cli_test(reconstruct.no-place RC 64 CMD "${CUT40} && ${RC_} c.exr --lights c.json --date 2005-06-21"
  STDERR "where was the probe taken")
cli_test(reconstruct.no-date RC 64 CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53 --lon 34"
  STDERR "when was the probe taken")
cli_test(reconstruct.no-sun RC 65
  CMD "${TOOLS_DIR}/probe-sky -o s.exr --sun-elevation 40 --no-sun --width 256 > /dev/null && ${TOOLS_DIR}/probe-sun-extract s.exr -o c.exr --lights-out c.json > /dev/null && ${RC_} c.exr --lights c.json --lat 53 --lon 34 --date 2005-06-21"
  STDERR "no extracted sun to derive the time of day from")
# A sky no CIE sky describes (100 % noise on every pixel): the fit says so.
cli_test(reconstruct.fit-cannot-fit RC 65
  CMD "${CUT40} && ${TOOLS_DIR}/probe-sky -o n.exr --sun-elevation 40 --sun-azimuth 180 --width 512 --noise 2 > /dev/null && ${RC_} n.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --sky fit"
  STDERR "is off by more than [0-9]+ % on half of the visible sky: the model cannot fit this sky")
cli_test(reconstruct.bad-sky-point RC 64
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53 --lon 34 --date 2005-06-21 --morning --sky-point 90"
  STDERR "--sky-point wants two numbers")

# --scale-to map keeps the map's nits (a lux-meter calibration) and scales the sun with the sky.
cli_test(reconstruct.scale-to-map RC 0
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --scale-to map --json"
  STDOUT "\"scale_to\":\"map\",\"nits_per_unit_in\":179\\.0,\"nits_rule_in\":\"file-probe:nitsPerUnit\",\"nits_per_unit\":179\\.0,\"sky_scale\":1\\.0,")
cli_test(reconstruct.sky-pixel RC 0
  CMD "${CUT40} && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --sky-pixel 100,40 --json"
  STDOUT "\"calibration\":{\"from\":\"--sky-pixel\",[^}]*\"pixel\":\\[100,40\\]")
# A mask that hides the whole sky leaves nothing to calibrate on; one of another size is refused.
cli_test(reconstruct.mask-hides-all RC 65
  CMD "${CUT40} && ${TOOLS_DIR}/probe-sky -o m.exr --model cie:5 --no-sun --zenith-luminance 179 --sun-elevation 40 --width 512 > /dev/null && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --mask m.exr"
  STDERR "no visible sky pixel")
cli_test(reconstruct.mask-wrong-size RC 65
  CMD "${CUT40} && ${TOOLS_DIR}/probe-sky -o m.exr --model cie:5 --no-sun --zenith-luminance 179 --sun-elevation 40 --width 256 > /dev/null && ${RC_} c.exr --lights c.json --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --mask m.exr"
  STDERR "\"m.exr\": the mask is 256x128, the probe 512x256")
# The lights embedded in the cut probe (probe:lights) serve when --lights is not given.
cli_test(reconstruct.embedded-lights RC 0
  CMD "${CUT40} && ${RC_} c.exr --lat 53.27 --lon 34.32 --date 2005-06-21 --morning --json"
  STDOUT "\"reconstructed\":[0-9.]+")
