# Man pages: one POD source per tool, with the shared blocks of man/common/ spliced in at
# @PROBE_*@ placeholders, built to roff by pod2man at build time and installed in section 1;
# and the overview probe-tools(7) from probe-tools.7.pod, whose tool list and SEE ALSO are made
# from the NAME lines of the tools' pages, so that it names every tool built and no other.
string(TIMESTAMP PROBE_MAN_DATE "%Y-%m-%d" UTC)  # honours SOURCE_DATE_EPOCH
foreach(part probe-options photometry-options io-options report-options progress-options exit-status
             limits-images limits-lights)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/common/${part}.pod content)
  string(TOUPPER ${part} key)
  string(REPLACE "-" "_" key ${key})
  set(PROBE_${key} "${content}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS common/${part}.pod)
endforeach()
set(PROBE_VERSION ${PROJECT_VERSION})

set(pages "")
# name: the page's name; section: 1 or 7; src: its POD source. Configures it into the build tree
# as NAME.pod (section 1, what the man tests read) or NAME.SECTION.pod, and builds NAME.SECTION.
function(probe_man_page name section src)
  if(section STREQUAL "1")
    set(pod ${CMAKE_CURRENT_BINARY_DIR}/${name}.pod)
  else()
    set(pod ${CMAKE_CURRENT_BINARY_DIR}/${name}.${section}.pod)
  endif()
  set(page ${CMAKE_CURRENT_BINARY_DIR}/${name}.${section})
  configure_file(${src} ${pod} @ONLY)
  add_custom_command(OUTPUT ${page}
    COMMAND ${POD2MAN} --section=${section} --center=probe-tools --release=probe-tools-${PROJECT_VERSION}
            --date=${PROBE_MAN_DATE} --name=${name} --errors=die ${pod} ${page}
    DEPENDS ${pod} VERBATIM)
  install(FILES ${page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  set(pages ${pages} ${page} PARENT_SCOPE)
  set(PROBE_MAN_PAGE_PODS ${PROBE_MAN_PAGE_PODS} ${pod} CACHE INTERNAL "")
endfunction()

set(PROBE_MAN_PAGE_PODS "" CACHE INTERNAL "")
set(PROBE_TOOL_LIST "")
set(PROBE_TOOL_PAGES "")
foreach(tool ${PROBE_TOOLS})
  probe_man_page(${tool} 1 ${CMAKE_CURRENT_SOURCE_DIR}/${tool}.pod)
  # "probe-x - what it does", the line after =head1 NAME, becomes an =item of probe-tools(7).
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${tool}.pod text)
  if(NOT text MATCHES "=head1 NAME\n\n${tool} - ([^\n]+)\n")
    message(FATAL_ERROR "man/${tool}.pod: no \"${tool} - description\" line after =head1 NAME")
  endif()
  string(APPEND PROBE_TOOL_LIST "=item B<${tool}>(1)\n\n${CMAKE_MATCH_1}.\n\n")
  list(APPEND PROBE_TOOL_PAGES "L<${tool}(1)>")
endforeach()
string(REPLACE ";" ", " PROBE_TOOL_PAGES "${PROBE_TOOL_PAGES}")
probe_man_page(probe-tools 7 ${CMAKE_CURRENT_SOURCE_DIR}/probe-tools.7.pod)
add_custom_target(man ALL DEPENDS ${pages})
set(PROBE_MAN_PAGES ${pages} CACHE INTERNAL "")
set(PROBE_MAN_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")
