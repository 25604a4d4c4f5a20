# Packaging checks: the version in project() (the single source of truth) and the top entry of
# debian/changelog agree, and the reference tables vendored in tests/data/reference are the
# project's master copy, byte for byte (when it is beside the checkout; Disabled otherwise, e.g. in
# a package build). Only the .tsv tables: the vendored README.md cites primary sources instead of
# the master copy's notes (tests/data/README.md).
add_test(NAME packaging.version-matches-changelog
  COMMAND ${CMAKE_COMMAND} -DNAME=${PROJECT_NAME} -DVERSION=${PROJECT_VERSION}
          -DCHANGELOG=${PROJECT_SOURCE_DIR}/debian/changelog -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake)

set(shared_reference ${PROJECT_SOURCE_DIR}/../shared/reference/data)
add_test(NAME packaging.reference-tables-match-shared
  COMMAND ${CMAKE_COMMAND} -DVENDORED=${PROJECT_SOURCE_DIR}/tests/data/reference
          -DORIGINAL=${shared_reference} -DPATTERN=*.tsv -P ${CMAKE_CURRENT_SOURCE_DIR}/same_files.cmake)
if(NOT IS_DIRECTORY ${shared_reference})
  set_tests_properties(packaging.reference-tables-match-shared PROPERTIES DISABLED TRUE)
endif()

# The overview page passes podchecker (the tools' pages are checked by tests/cli/man.cmake), and
# every page renders without a groff warning, the check lintian makes (man --warnings).
if(PODCHECKER)
  add_test(NAME man.probe-tools.7.podchecker
    COMMAND ${PODCHECKER} -warnings ${PROBE_MAN_BUILD_DIR}/probe-tools.7.pod)
endif()
find_program(MAN_PROGRAM man)
if(MAN_PROGRAM)
  foreach(page ${PROBE_MAN_PAGES})
    get_filename_component(n ${page} NAME)
    add_test(NAME man.${n}.groff COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/groff_warnings.sh ${page})
  endforeach()
endif()

# libprobe's layers include only lower layers (docs/architecture.md; scripts/layers.sh prints the
# graph and names any upward include).
add_test(NAME packaging.layers COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/layers.sh ${PROJECT_SOURCE_DIR})
