# Man pages: podchecker passes, and every long option --help prints is an =item of the page.
foreach(tool ${PROBE_TOOLS})
  if(PODCHECKER)
    add_test(NAME man.${tool}.podchecker COMMAND ${PODCHECKER} -warnings ${PROBE_MAN_BUILD_DIR}/${tool}.pod)
  endif()
  add_test(NAME man.${tool}.options
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/man_options.sh $<TARGET_FILE:${tool}> ${PROBE_MAN_BUILD_DIR}/${tool}.pod)
endforeach()
