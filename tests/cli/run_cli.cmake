# Runs one CLI test in its own fresh directory (safe under ctest -j) and checks its exit status
# exactly, stdout/stderr against regular expressions (stderr must be empty unless a pattern is
# given), and an optional shell check afterwards. Variables (-D): NAME, WORK, CMD, RC, SETUP,
# STDOUT, STDERR, CHECK, TOOLS (directory put first on PATH).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(ENV{PATH} "${TOOLS}:$ENV{PATH}")
set(ENV{TMPDIR} "${WORK}")
if(SETUP)
  execute_process(COMMAND sh -c "${SETUP}" WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE r
                  OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "${NAME}: setup failed (${r}): ${SETUP}\n${o}${e}")
  endif()
endif()
execute_process(COMMAND sh -c "${CMD}" WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(report "command: ${CMD}\nexit: ${rc}\nstdout:\n${out}\nstderr:\n${err}")
if(NOT rc STREQUAL "${RC}")
  message(FATAL_ERROR "${NAME}: expected exit ${RC}\n${report}")
endif()
if(DEFINED STDOUT AND NOT out MATCHES "${STDOUT}")
  message(FATAL_ERROR "${NAME}: stdout does not match '${STDOUT}'\n${report}")
endif()
if(DEFINED STDERR)
  if(NOT err MATCHES "${STDERR}")
    message(FATAL_ERROR "${NAME}: stderr does not match '${STDERR}'\n${report}")
  endif()
elseif(NOT err STREQUAL "")
  message(FATAL_ERROR "${NAME}: unexpected stderr\n${report}")
endif()
if(CHECK)
  execute_process(COMMAND sh -c "${CHECK}" WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE r
                  OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "${NAME}: check failed: ${CHECK}\n${o}${e}\n${report}")
  endif()
endif()
