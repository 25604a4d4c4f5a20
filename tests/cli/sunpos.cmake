# probe-sunpos: a line filter. Exact exit status, an ERROR line in place of each bad line, the
# JSON record's fields, published solar positions, the reference table and the Bryansk place.
# (No ';' in these strings: CMake would split them into lists. Multi-line input comes from
# printf, whose \n CMake passes as \\n.)
set(P probe-sunpos)

cli_test(sunpos.help RC 0 CMD "${P} --help" STDOUT "Usage:.*--place-names.*--json")
cli_test(sunpos.version RC 0 CMD "${P} --version" STDOUT "^probe-sunpos ${PROJECT_VERSION}\n$")
cli_test(sunpos.bad-option RC 64 CMD "${P} --frobnicate" STDERR "frobnicate")
cli_test(sunpos.unknown-zone RC 64 CMD "echo 2024-06-01T12:00 0 0 | ${P} --tz Mars/Olympus"
  STDERR "unknown time zone \"Mars/Olympus\"")
cli_test(sunpos.bad-precision RC 64 CMD "${P} -p 40 --input-string x" STDERR "precision")
cli_test(sunpos.missing-file RC 66 CMD "${P} nope.txt" STDERR "\"nope.txt\": No such file")
cli_test(sunpos.empty-input RC 0 CMD "${P} < /dev/null" STDOUT "^$")

# Reda & Andreas (2004/2008), Table A5.1: 2003-10-17 12:30:30 MST (-07:00) at 39.742476 N
# 105.1786 W, 1830.14 m, 820 mbar, 11 °C, ΔT 67 s: topocentric zenith 50.11162°, azimuth
# 194.34024° (published to 5 decimals, which is what -p 5 prints).
cli_test(sunpos.spa-worked-example RC 0
  CMD "echo '2003-10-17T12:30:30-07:00 39.742476 -105.1786 1830.14 820 11' | ${P} --delta-t 67"
  STDOUT "^50\\.11162 194\\.34024\n$")
# The same instant as a local time, with a comment. The paper's "MST" is −07:00, which Arizona
# keeps all year; Denver itself was on MDT (−06:00) that day, an hour different.
cli_test(sunpos.local-time-tz RC 0
  CMD "echo '2003-10-17 12:30:30 39.742476 -105.1786 1830.14 820 11 # SRRL' | ${P} --delta-t 67 --tz America/Phoenix"
  STDOUT "^50\\.11162 194\\.34024 # SRRL\n$")
cli_test(sunpos.local-time-mdt RC 0
  CMD "echo '2003-10-17 13:30:30 39.742476 -105.1786 1830.14 820 11' | ${P} --delta-t 67 --tz America/Denver --json"
  STDOUT "^{\"utc\":\"2003-10-17T19:30:30Z\",[^\n]*\"zone_abbreviation\":\"MDT\"[^\n]*\"zenith_deg\":50\\.11162,\"azimuth_deg\":194\\.34024,")

# tests/data/reference/sun_cases.tsv, row "inside leap second 23:59:60.5 UTC", fed the file's
# ΔT and UT1 − UTC: within 0.0003° (the SPA's stated accuracy, squared 9e-8) of the SPA columns
# (apparent 69.8617980 139.8250970, true zenith 69.9064436).
set(LEAP_CASE "echo '2016-12-31T23:59:60.500Z 35 139.7 40 1008.45 14.74' | ${P} -p 7 --delta-t 68.5927 --dut1 -0.408713")
cli_test(sunpos.reference-leap-second RC 0
  CMD "${LEAP_CASE} | awk '{ print (($1 - 69.8617980)^2 < 9e-8 && ($2 - 139.8250970)^2 < 9e-8) ? \"ok\" : \"off \" $0 }'"
  STDOUT "^ok\n$")
cli_test(sunpos.reference-leap-second-true RC 0
  CMD "${LEAP_CASE} --true | awk '{ print (($1 - 69.9064436)^2 < 9e-8 && ($2 - 139.8250970)^2 < 9e-8) ? \"ok\" : \"off \" $0 }'"
  STDOUT "^ok\n$")

# The paper's example place (Valiev et al. §4): "Bryansk, Russia" and "Брянск" are 53.27°N 34.32°E
# in Europe/Moscow, so 12:00 local on 2024-06-01 is 09:00 UTC (MSK, +03:00 all year).
foreach(name "Bryansk, Russia" "Брянск" "bryansk, RU")
  string(MAKE_C_IDENTIFIER "${name}" id)
  cli_test(sunpos.place-${id} RC 0 CMD "echo '2024-06-01T12:00 ${name}' | ${P} --place-names --json"
    STDOUT "^{\"utc\":\"2024-06-01T09:00:00Z\",[^\n]*\"time_zone\":\"Europe/Moscow\",\"zone_abbreviation\":\"MSK\",\"latitude_deg\":53\\.27[0-9]*,\"longitude_deg\":34\\.32[0-9]*,[^\n]*\"label\":\"Bryansk, RU, 10\"[^\n]*}\n$")
endforeach()
cli_test(sunpos.place-verbose RC 0 CMD "echo '2024-06-01T12:00 Брянск' | ${P} --place-names -v"
  STDOUT "^[0-9.]+ [0-9.]+\n$" STDERR "line 1: \"Брянск\" is Bryansk, RU, 10 \\(53\\.27096, 34\\.32143, Europe/Moscow\\)")
cli_test(sunpos.place-unknown RC 1 CMD "echo '2024-06-01T12:00Z Xyzzyville' | ${P} --place-names"
  STDOUT "^ERROR: no place \"Xyzzyville\" in the gazetteer[^\n]*\n$")
cli_test(sunpos.place-ambiguous RC 1 CMD "echo '2024-06-01T12:00 Springfield' | ${P} --place-names"
  STDOUT "^ERROR: place \"Springfield\": [0-9]+ places match[^\n]*\"Springfield, US, IL\"")
# Coordinates in any notation also work as PLACE (UTM here), with no zone of their own.
cli_test(sunpos.place-utm RC 0 CMD "echo '2024-06-01T09:00Z 36N 588030 5903119' | ${P} --place-names -p 2"
  STDOUT "^32\\.07 162\\.09\n$")

# DMS with hemisphere letters as tokens of their own, commas between fields, elevation after.
cli_test(sunpos.dms RC 0
  CMD "printf '2024-06-01T09:00Z 53d16m N, 34d19m E\\n2024-06-01T09:00Z 53°16′N 34°19′E 0\\n' | ${P} -p 3"
  STDOUT "^32\\.065 162\\.083\n32\\.065 162\\.083\n$")

# A bad line gives ERROR in its place; the others are answered; exit 1 at the end. Blank and
# comment lines are copied, keeping the output in step with the input.
cli_test(sunpos.bad-lines RC 1
  CMD "printf '# header\\n2024-06-01T09:00Z 53.27 34.32\\n2024-06-01T09:00Z 95 10\\n\\n2024-06-01 09:00 53.27 34.32\\ngarbage 53.27 34.32\\ngarbage\\n2024-06-01T09:00Z 53.27 34.32 1e9\\n2024-06-01T09:00Z 53.27 34.32\\n' | ${P} -p 2"
  STDOUT "^# header\n32\\.07 162\\.09\nERROR: coordinates \"95 10\": Latitude 95d[^\n]*\n\nERROR: time \"2024-06-01 09:00\" is a local time[^\n]*\nERROR: time \"garbage\" is not ISO 8601[^\n]*\nERROR: expected TIME LAT LON[^\n]*\nERROR: [^\n]*elevation[^\n]*\n32\\.07 162\\.09\n$")
cli_test(sunpos.bad-lines-json RC 1
  CMD "printf '# header\\n2024-06-01T09:00Z 53.27 34.32\\n2024-06-01T09:00Z 95 10\\n' | ${P} --json"
  STDOUT "^{\"utc\":[^\n]*}\n{\"error\":\"coordinates [^\n]*\",\"input\":\"2024-06-01T09:00Z 95 10\",\"line\":3}\n$")

# Daylight saving on both sides of a change (Europe/Berlin, 2024-03-31: 02:00 CET → 03:00 CEST).
cli_test(sunpos.dst-gap RC 1
  CMD "printf '2024-03-31T01:59 52.52 13.40\\n2024-03-31T02:30 52.52 13.40\\n2024-03-31T03:00 52.52 13.40\\n' | ${P} --tz Europe/Berlin --json"
  STDOUT "^{\"utc\":\"2024-03-31T00:59:00Z\",[^\n]*\"zone_abbreviation\":\"CET\"[^\n]*}\n{\"error\":\"time \\\\\"2024-03-31T02:30\\\\\" does not exist in Europe/Berlin[^\n]*}\n{\"utc\":\"2024-03-31T01:00:00Z\",[^\n]*\"zone_abbreviation\":\"CEST\"")
# America/New_York, 2024-11-03: 01:30 happens twice; --ambiguous chooses.
cli_test(sunpos.dst-ambiguous RC 1 CMD "echo '2024-11-03T01:30 40.71 -74.01' | ${P} --tz America/New_York"
  STDOUT "^ERROR: [^\n]*happens twice in America/New_York[^\n]*-04:00 EDT[^\n]*-05:00 EST")
cli_test(sunpos.dst-latest RC 0 CMD "echo '2024-11-03T01:30 40.71 -74.01' | ${P} --tz America/New_York --ambiguous latest --json"
  STDOUT "^{\"utc\":\"2024-11-03T06:30:00Z\",[^\n]*\"utc_offset_s\":-18000\\.0,")

# Every field of the JSON record, in order.
cli_test(sunpos.json-fields RC 0 CMD "echo '2024-06-01T12:00 Bryansk, Russia' | ${P} --place-names --json"
  STDOUT "^{\"utc\":\"[^\"]+\",\"input_time\":\"2024-06-01T12:00\",\"utc_offset_s\":10800\\.0,\"time_zone\":\"Europe/Moscow\",\"zone_abbreviation\":\"MSK\",\"latitude_deg\":[-0-9.]+,\"longitude_deg\":[-0-9.]+,\"elevation_m\":0\\.0,\"pressure_hpa\":1013\\.25,\"temperature_c\":15\\.0,\"place\":{\"name\":\"Bryansk\",\"country_code\":\"RU\",\"country\":\"Russia\",\"admin1\":\"10\",\"time_zone\":\"Europe/Moscow\",\"population\":[0-9]+,\"geonames_id\":571476,\"label\":\"Bryansk, RU, 10\"},\"zenith_deg\":[-0-9.]+,\"azimuth_deg\":[-0-9.]+,\"elevation_deg\":[-0-9.]+,\"true_zenith_deg\":[-0-9.]+,\"true_azimuth_deg\":[-0-9.]+,\"true_elevation_deg\":[-0-9.]+,\"refraction_deg\":[-0-9.]+,\"declination_deg\":[-0-9.]+,\"hour_angle_deg\":[-0-9.]+,\"equation_of_time_min\":[-0-9.]+,\"earth_sun_distance_au\":[-0-9.]+,\"angular_radius_deg\":[-0-9.]+,\"julian_day_ut1\":[-0-9.]+,\"delta_t_s\":[-0-9.]+,\"dut1_s\":0\\.0,\"sunrise_utc\":\"[^\"]+\",\"transit_utc\":\"[^\"]+\",\"sunset_utc\":\"[^\"]+\",\"transit_elevation_deg\":[-0-9.]+}\n$")

# The standard atmosphere's pressure at the elevation when the line gives none: ISO 2533's
# table gives 795.01 hPa at 2000 m geometric altitude (794.95 at 2000 m geopotential).
cli_test(sunpos.isa-pressure RC 0 CMD "echo '2024-06-01T09:00Z 53.27 34.32 2000' | ${P} --json"
  STDOUT "\"elevation_m\":2000\\.0,\"pressure_hpa\":795\\.01,")
# Sunrise, transit and sunset are those of the local day, in order, though west of Greenwich the
# evening's sunset is in the next UT day (SPA A.2 alone would give the previous evening's) and
# east of it the morning's sunrise in the previous one.
cli_test(sunpos.rise-set-local-day RC 0
  CMD "printf '2003-10-17T12:30:30-07:00 39.742476 -105.1786\\n2024-06-01T12:00+12:00 -41.29 174.78\\n' | ${P} --rise-set -p 1"
  STDOUT "^[0-9.]+ [0-9.]+ 2003-10-17T13:[0-9:]+Z 2003-10-17T18:[0-9:]+Z 2003-10-18T00:[0-9:]+Z\n[0-9.]+ [0-9.]+ 2024-05-31T19:[0-9:]+Z 2024-06-01T00:[0-9:]+Z 2024-06-01T05:[0-9:]+Z\n$")
# Polar day at Longyearbyen on the solstice: no sunrise or sunset.
cli_test(sunpos.polar-day RC 0 CMD "echo '2024-06-21T12:00:00Z 78.22 15.65' | ${P} --rise-set -p 1"
  STDOUT "^55\\.2 197\\.0 - 2024-06-21T10:5[0-9:.]+Z -\n$")
# --input-string with another line separator.
cli_test(sunpos.input-string RC 0
  CMD "${P} --line-separator '|' --input-string '2024-06-01T09:00Z 53.27 34.32|2024-06-01T09:00Z 53.27 34.32' -p 1"
  STDOUT "^32\\.1 162\\.1\n32\\.1 162\\.1\n$")

# All 200 cases of the reference table through the tool, each with its own ΔT and UT1 − UTC:
# true position within 0.0003° (great circle) of the SPA columns, apparent within 0.001° above 5°
# (the required accuracy; measured: 1.0e-5° for both).
cli_test(sunpos.reference-table RC 0
  CMD "sh ${CMAKE_CURRENT_SOURCE_DIR}/sunpos_cases.sh ${PROJECT_SOURCE_DIR}/tests/data/reference/sun_cases.tsv"
  STDOUT "^200 cases, 0 bad, true [0-9.]+ apparent [0-9.]+\nok\n$")
