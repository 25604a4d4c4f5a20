# CLI tests: each runs a tool through run_cli.cmake in a fresh directory and checks the exact
# exit status, stdout/stderr patterns (unexpected stderr fails) and a shell check afterwards.
set(CLI_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
set(CLI_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(SAMPLE ${PROJECT_SOURCE_DIR}/examples/probes/rooitou_park_1k.hdr)
set(SHARED ${PROJECT_SOURCE_DIR}/../shared)
set(TOOLS_DIR $<TARGET_FILE_DIR:probe-convert>)
# Leaves no temporary or partial file behind in the test directory (hidden .NAME.XXXXXX files).
set(NO_LEFTOVERS "test -z \"$(ls -A | grep -v -e '^in' -e '^ok')\"")

function(cli_test name)
  cmake_parse_arguments(T "" "RC;STDOUT;STDERR" "CMD;SETUP;CHECK" ${ARGN})
  set(args -DNAME=${name} -DWORK=${CLI_WORK}/${name} -DTOOLS=${TOOLS_DIR} -DRC=${T_RC}
           "-DCMD=${T_CMD}")
  if(T_SETUP)
    list(APPEND args "-DSETUP=${T_SETUP}")
  endif()
  if(DEFINED T_STDOUT)
    list(APPEND args "-DSTDOUT=${T_STDOUT}")
  endif()
  if(DEFINED T_STDERR)
    list(APPEND args "-DSTDERR=${T_STDERR}")
  endif()
  if(T_CHECK)
    list(APPEND args "-DCHECK=${T_CHECK}")
  endif()
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} ${args} -P ${CLI_DRIVER})
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/convert.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/range.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/sky.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/shared_probes.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/man.cmake)
