# A sun clipped flat (the paper's central case): clear skies whose sun was under-exposed 3–10×
# and clipped at 1.5–4× the circumsolar sky, with and without hidden sky, through extraction,
# compensation and reconstruction (clipped_sun_roundtrip.sh: the sun found saturated within its
# radius; its illuminance back within 3 % of probe-sky's truth).
set(CS "sh ${CMAKE_CURRENT_SOURCE_DIR}/clipped_sun_roundtrip.sh ${TOOLS_DIR}")
set(CS_OK "round trip ok\n$")
# name: CIE type, latitude, longitude, instant (the elevation it gives), under-exposure, clip
foreach(c
    "type12-61deg;12;52;0;2024-06-21T12:00Z;5;2"
    "type11-18deg;11;52;0;2024-06-21T06:00Z;3;1.5"
    "type13-80deg;13;10;0;2024-03-20T12:00Z;10;4"
    "type12-48deg;12;40;0;2024-06-21T09:00Z;7;3"
    "type12-9deg;12;52;0;2024-06-21T05:00Z;5;2"
    "type11-45deg;11;52;0;2024-06-21T09:00Z;10;1.5"
    "type13-25deg;13;52;0;2024-03-20T09:00Z;4;2.5")
  list(GET c 0 name)
  list(SUBLIST c 1 6 a)
  list(JOIN a " " args)
  cli_test(clipped-sun.${name} RC 0 CMD "${CS} ${args} \"\"" STDOUT "${CS_OK}")
endforeach()
# Hidden sky: buildings to 25° and foliage; reconstruction still within 3 % (compensation scales to
# the sky it sees, so it is not judged here).
cli_test(clipped-sun.type12-45deg-buildings-trees RC 0
  CMD "${CS} 12 52 0 2024-06-21T09:00Z 5 2 \"--buildings-deg 25 --trees 0.3\"" STDOUT "${CS_OK}")
cli_test(clipped-sun.type11-60deg-trees RC 0
  CMD "${CS} 11 40 0 2024-06-21T10:00Z 8 2.5 \"--trees 0.6\"" STDOUT "${CS_OK}")
cli_test(clipped-sun.type13-60deg-trees RC 0
  CMD "${CS} 13 40 0 2024-06-21T10:00Z 10 1.5 \"--trees 0.6\"" STDOUT "${CS_OK}")
