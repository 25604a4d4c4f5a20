# Man pages: one POD source per tool, with the shared blocks of man/common/ spliced in at
# @PROBE_*@ placeholders, built to roff by pod2man at build time and installed in section 1.
string(TIMESTAMP PROBE_MAN_DATE "%Y-%m-%d" UTC)  # honours SOURCE_DATE_EPOCH
foreach(part probe-options photometry-options io-options report-options exit-status)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/common/${part}.pod content)
  string(TOUPPER ${part} key)
  string(REPLACE "-" "_" key ${key})
  set(PROBE_${key} "${content}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS common/${part}.pod)
endforeach()
set(PROBE_VERSION ${PROJECT_VERSION})

set(pages "")
foreach(tool ${PROBE_TOOLS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${tool}.pod)
  set(pod ${CMAKE_CURRENT_BINARY_DIR}/${tool}.pod)
  set(page ${CMAKE_CURRENT_BINARY_DIR}/${tool}.1)
  configure_file(${src} ${pod} @ONLY)
  add_custom_command(OUTPUT ${page}
    COMMAND ${POD2MAN} --section=1 --center=probe-tools --release=probe-tools-${PROJECT_VERSION}
            --date=${PROBE_MAN_DATE} --name=${tool} --errors=die ${pod} ${page}
    DEPENDS ${pod} VERBATIM)
  list(APPEND pages ${page})
endforeach()
add_custom_target(man ALL DEPENDS ${pages})
install(FILES ${pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
set(PROBE_MAN_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")
