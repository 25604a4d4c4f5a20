# probe-sky: the truth it writes is what probe-range measures, and the sun's energy is exact at
# any resolution. Why 0.1 %: the required bound; the sky is sampled at 2×2 points per pixel.
set(S probe-sky)
# Numbers are picked out of the JSON with sed (the lights writer puts one key per line); rel.sh
# compares them. (No ';' in these strings: CMake would split them into lists.)
set(REL "sh ${CMAKE_CURRENT_SOURCE_DIR}/rel.sh")
set(GET_TRUTH "sed -n 's/.*\"total\": \\([0-9.e+-]*\\).*/\\1/p' t.json")
set(GET_SUN_H "sed -n 's/.*\"sun_horizontal_lux\": \\([0-9.e+-]*\\).*/\\1/p' t.json")
set(GET_RANGE_H "sed 's/.*\"horizontal_illuminance_lux\":\\([0-9.e+-]*\\),\"downward.*/\\1/'")

cli_test(sky.help RC 0 CMD "${S} --help" STDOUT "Usage:.*--truth.*--sun-elevation")
cli_test(sky.version RC 0 CMD "${S} --version" STDOUT "^probe-sky ${PROJECT_VERSION}\n$")
cli_test(sky.needs-elevation RC 64 CMD "${S} -o x.exr" STDERR "give the sun's position: --sun-elevation.*--place.*--time"
  CHECK "${NO_LEFTOVERS}")
cli_test(sky.bad-model RC 64 CMD "${S} --model cie:16 --sun-elevation 30 -o x.exr" STDERR "cie" CHECK "${NO_LEFTOVERS}")
cli_test(sky.sun-below-horizon RC 64 CMD "${S} --sun-elevation -5 -o x.exr" STDERR "0…90" CHECK "${NO_LEFTOVERS}")
cli_test(sky.conflicting-scales RC 64 CMD "${S} --sun-elevation 30 --zenith-luminance 1 --sky-illuminance 2 -o x.exr"
  STDERR "excludes")

set(GET_MEAN "sed 's/.*\"whole\":{[^}]*\"mean_cd_m2\":\\([0-9.e+-]*\\).*/\\1/'")
set(GET_EDN "sed -n 's/.*\"sun_direct_normal_lux\": \\([0-9.e+-]*\\).*/\\1/p' t.json")
# The sun's energy ∫ L dΩ (mean luminance × 4π, with the sun minus without) is exact at any
# width, even when the disk is smaller than a pixel (256: 1.4° pixels, a 0.53° sun). A black
# ground keeps the sun's light on the ground out of the difference.
foreach(w 256 1024 4096)
  cli_test(sky.sun-energy-${w} RC 0
    CMD "${S} -q --ground-albedo 0 --sun-elevation 25 --width ${w} --float -o s.exr --truth t.json && ${S} -q --ground-albedo 0 --sun-elevation 25 --width ${w} --float --no-sun -o n.exr && probe-range --json s.exr > a.json && probe-range --json n.exr > b.json"
    CHECK "${REL} $(awk -v a=$(${GET_MEAN} a.json) -v b=$(${GET_MEAN} b.json) 'BEGIN{print (a-b)*4*3.14159265358979}') $(${GET_EDN}) 0.001")
endforeach()
# Horizontal illuminance, sky and sun together, at the required widths (16k is left to bench/:
# it takes minutes on two cores). Below 1k a sub-pixel sun's cos θ is only known to the pixel.
foreach(w 1024 4096)
  cli_test(sky.truth-matches-range-${w} RC 0
    CMD "${S} -q --sun-elevation 40 --sun-azimuth 30 --width ${w} --float -o s.exr --truth t.json && probe-range --json s.exr > r.json"
    CHECK "${REL} $(${GET_RANGE_H} r.json) $(${GET_TRUTH}) 0.001")
endforeach()

# Other layouts at 2048 (ball 1024 px): the ball's rim pixels are stretched, so at 1024 its sun's
# cos θ spread reaches 0.15 %.
foreach(to cube-vcross mirrorball angular)
  cli_test(sky.truth-in-${to} RC 0
    CMD "${S} -q --model cie:7 --sun-elevation 60 --to ${to} --width 2048 --float -o s.exr --truth t.json && probe-range --json s.exr > r.json"
    CHECK "${REL} $(${GET_RANGE_H} r.json) $(${GET_TRUTH}) 0.001")
endforeach()

cli_test(sky.clipped-sun-is-flagged RC 0
  CMD "${S} -q --sun-elevation 30 --clip 2000 --width 1024 -o s.exr && probe-range --json s.exr"
  STDOUT "\"sun_likely_clipped\":true.*\"plateau\":true")
cli_test(sky.under-exposed-sun RC 0
  CMD "${S} -q --ground-albedo 0 --sun-elevation 30 --sun-scale 0.2 --width 1024 --float -o s.exr --truth t.json && ${S} -q --ground-albedo 0 --sun-elevation 30 --no-sun --width 1024 --float -o n.exr && probe-range --json s.exr > a.json && probe-range --json n.exr > b.json"
  CHECK "${REL} $(awk -v a=$(${GET_MEAN} a.json) -v b=$(${GET_MEAN} b.json) 'BEGIN{print (a-b)*4*3.14159265358979/0.2}') $(${GET_EDN}) 0.001")
cli_test(sky.occluders-and-noise RC 0
  CMD "${S} -q --sun-elevation 30 --buildings-deg 20 --trees 0.3 --noise 0.02 --width 512 -o s.exr --truth t.json && probe-range --json s.exr"
  STDOUT "\"verdict\"" CHECK "grep -q '\"buildings_deg\": 20' t.json")
cli_test(sky.truth-is-a-lights-document RC 0
  CMD "${S} -q --sun-elevation 30 --sun-azimuth 90 --orientation 90 --width 256 -o s.exr --truth t.json && cat t.json"
  STDOUT "\"format\": \"probe-lights/1\".*\"kind\": \"sun\".*\"azimuth_deg\": 0\\.0,.*\"elevation_deg\": 30\\.0")

# Place and time: the sun is where probe-sunpos puts it for the same input, read by the
# same rules (gazetteer name and its zone, DMS, --tz, offsets). Why 2e-9°: probe-sunpos prints
# 9 decimals (half a unit of the last is 5e-10); both run the same SPA, so only a different
# reading of the place, the time or the air would show, and that is ≥ 1e-4°.
set(GET_ELEV "sed 's/.*\"sun_elevation_deg\":\\([-0-9.e+]*\\).*/\\1/' j.json")
set(GET_AZ "sed 's/.*\"sun_compass_azimuth_deg\":\\([-0-9.e+]*\\).*/\\1/' j.json")
set(SAME_AS_SUNPOS "awk -v e=$(${GET_ELEV}) -v a=$(${GET_AZ}) -v z=$(cut -d' ' -f1 p.txt) -v b=$(cut -d' ' -f2 p.txt) 'BEGIN{d=e-(90-z)\n if(d<0)d=-d\n f=a-b\n if(f<0)f=-f\n print e, a, d, f\n exit !(d<2e-9 && f<2e-9)}'")
cli_test(sky.place-time-matches-sunpos RC 0
  CMD "${S} -q --place Bryansk --time 2024-06-01T12:00 --width 64 --json -o s.exr > j.json && echo '2024-06-01T12:00 Bryansk' | probe-sunpos --place-names -p 9 > p.txt"
  CHECK "${SAME_AS_SUNPOS}")
cli_test(sky.place-time-cyrillic-morning RC 0
  CMD "${S} -q --place Брянск --time 2024-12-21T09:30 --width 64 --json -o s.exr > j.json && echo '2024-12-21T09:30 Брянск' | probe-sunpos --place-names -p 9 > p.txt"
  CHECK "${SAME_AS_SUNPOS}")
cli_test(sky.lat-lon-dms-offset RC 0
  CMD "${S} -q --lat 53d16m15s --lon 34d19m17s --time 2024-06-01T15:45:10+03:00 --width 64 --json -o s.exr > j.json && echo '2024-06-01T15:45:10+03:00 53d16m15s 34d19m17s' | probe-sunpos -p 9 > p.txt"
  CHECK "${SAME_AS_SUNPOS}")
# At 1000 m the refraction uses the ISO 2533 pressure (tested in atmosphere_test.cpp), which
# probe-sunpos is given here: its own default formula differs by 0.01 hPa (2.6e-7° here).
set(GET_HPA "sed 's/.*\"pressure_hpa\":\\([0-9.e+]*\\).*/\\1/' j.json")
cli_test(sky.lat-lon-tz-elevation RC 0
  CMD "${S} -q --lat -33.87 --lon 151.21 --elevation-m 1000 --tz Australia/Sydney --time 2024-01-15T10:00 --width 64 --json -o s.exr > j.json && echo \"2024-01-15T10:00 -33.87 151.21 1000 $(${GET_HPA}) 15\" | probe-sunpos --tz Australia/Sydney -p 9 > p.txt"
  CHECK "${SAME_AS_SUNPOS}")
# The JSON records where and when, and the position used.
cli_test(sky.place-time-json RC 0
  CMD "${S} -q --place Bryansk --time 2024-06-01T12:00 --width 64 --json -o s.exr"
  STDOUT "\"sun_elevation_deg\":57\\.93[0-9]*,\"sun_compass_azimuth_deg\":162\\.09[0-9]*,\"day_of_year\":153,\"place\":{\"label\":\"Bryansk, RU, 10\",[^}]*\"latitude_deg\":53\\.27[0-9]*,\"longitude_deg\":34\\.32[0-9]*,[^}]*\"time_zone\":\"Europe/Moscow\"},\"time\":{\"input\":\"2024-06-01T12:00\",\"utc\":\"2024-06-01T09:00:00Z\",\"utc_offset_s\":10800\\.0,\"time_zone\":\"Europe/Moscow\",\"zone_abbreviation\":\"MSK\"},\"solar_position\":{[^}]*\"elevation_deg\":57\\.93")
cli_test(sky.place-time-truth RC 0
  CMD "${S} -q --place Bryansk --time 2024-06-01T12:00 --width 64 -o s.exr --truth t.json && cat t.json"
  STDOUT "\"elevation_deg\": 57\\.93.*\"utc\": \"2024-06-01T09:00:00Z\".*\"solar_position\"")
# The capture metadata in the files, read back by OpenImageIO (OpenEXR: UTC = local + utcOffset)
# and from the Radiance header text.
find_program(OIIOTOOL oiiotool)
if(OIIOTOOL)
  cli_test(sky.exr-capture-attributes RC 0
    CMD "${S} -q --place Bryansk --time 2024-06-01T12:00 --elevation-m 180 --width 64 -o s.exr > /dev/null && ${OIIOTOOL} --info -v s.exr"
    STDOUT "altitude: 180.*DateTime: \"2024:06:01 12:00:00\".*latitude: 53\\.27.*longitude: 34\\.32.*utcOffset: -10800")
endif()
cli_test(sky.hdr-capture-lines RC 0
  CMD "${S} -q --place Bryansk --time 2024-06-01T12:00 --width 64 -o s.hdr > /dev/null && head -c 400 s.hdr"
  STDOUT "\nCAPDATE=2024:06:01 12:00:00\nGMT=2024:06:01 09:00:00\nLATLONG=53\\.270960 34\\.321430\n")
# Errors: night, conflicting or missing options, a local time without a zone. Exit 64, no file.
cli_test(sky.night-is-an-error RC 64 CMD "${S} --place Bryansk --time 2024-06-01T01:00 -o x.exr"
  STDERR "the sun is below the horizon at 2024-05-31T22:00:00Z in Bryansk, RU, 10 \\(elevation -14\\.5[0-9] degrees\\). probe-sky renders daytime skies"
  CHECK "${NO_LEFTOVERS}")
cli_test(sky.elevation-and-time-conflict RC 64
  CMD "${S} --sun-elevation 30 --place Bryansk --time 2024-06-01T12:00 -o x.exr" STDERR "--sun-elevation excludes --place"
  CHECK "${NO_LEFTOVERS}")
cli_test(sky.azimuth-and-time-conflict RC 64
  CMD "${S} --sun-azimuth 90 --lat 53 --lon 34 --time 2024-06-01T12:00Z -o x.exr" STDERR "--sun-azimuth excludes --lat"
  CHECK "${NO_LEFTOVERS}")
cli_test(sky.place-and-lat-conflict RC 64
  CMD "${S} --place Bryansk --lat 53 --lon 34 --time 2024-06-01T12:00 -o x.exr" STDERR "--place excludes --lat")
cli_test(sky.day-of-year-and-time-conflict RC 64
  CMD "${S} --place Bryansk --time 2024-06-01T12:00 --day-of-year 10 -o x.exr" STDERR "--time excludes --day-of-year")
cli_test(sky.place-without-time RC 64 CMD "${S} --place Bryansk -o x.exr" STDERR "with --time")
cli_test(sky.time-without-place RC 64 CMD "${S} --time 2024-06-01T12:00Z -o x.exr" STDERR "--time needs --place")
cli_test(sky.lat-without-lon RC 64 CMD "${S} --lat 53 --time 2024-06-01T12:00Z -o x.exr" STDERR "--lat requires --lon")
cli_test(sky.local-time-needs-tz RC 64 CMD "${S} --lat 53 --lon 34 --time 2024-06-01T12:00 -o x.exr"
  STDERR "is a local time and 53 34 has no time zone: give --tz ZONE" CHECK "${NO_LEFTOVERS}")
cli_test(sky.unknown-place RC 64 CMD "${S} --place Nowhereville --time 2024-06-01T12:00 -o x.exr"
  STDERR "no place \"Nowhereville\"")
cli_test(sky.missing-local-time RC 64 CMD "${S} --place Berlin --time 2024-03-31T02:30 -o x.exr" STDERR "does not exist in Europe/Berlin")
# The daylight follows the sky's type: an overcast type gets RP-21's overcast sky (0.3 + 21 sin α
# klx) and no sun unless asked for. Regression: cie:1 got a 102 klx clear-sky sun.
cli_test(sky.overcast-type-has-no-sun RC 0
  CMD "${S} -q --model cie:1 --sun-elevation 40 --width 256 -o s.exr --truth t.json > /dev/null"
  CHECK "test \"$(jq -c '[(.lights | length), .truth.daylight, .truth.daylight_rule, .truth.sun_rule]' t.json)\" = '[0,\"overcast\",\"the model'\"'\"'s type (cie:1)\",\"none: RP-21'\"'\"'s overcast sky has no direct sun\"]' && ${REL} $(jq .truth.sky_horizontal_lux t.json) 13798.5 0.001")
cli_test(sky.overcast-type-sun-on-request RC 0
  CMD "${S} -q --model cie:3 --sun-elevation 40 --sun-illuminance 5000 --width 256 -o s.exr --truth t.json > /dev/null"
  CHECK "${REL} $(jq '.lights[0].illuminance_lux' t.json) 5000 1e-9 && test \"$(jq -r .truth.sun_rule t.json)\" = --sun-illuminance")
cli_test(sky.partly-cloudy-type RC 0
  CMD "${S} -q --model cie:8 --sun-elevation 40 --width 256 -o s.exr --truth t.json > /dev/null"
  CHECK "test $(jq -r .truth.daylight t.json) = partly-cloudy && ${REL} $(jq .truth.sun_direct_normal_lux t.json) 36796 0.001")
cli_test(sky.ies-sky-overrides-the-type RC 0
  CMD "${S} -q --model cie:1 --ies-sky clear --sun-elevation 40 --width 256 -o s.exr --truth t.json > /dev/null"
  CHECK "test $(jq -r .truth.daylight_rule t.json) = --ies-sky && ${REL} $(jq .truth.sun_direct_normal_lux t.json) 91992 0.001")
