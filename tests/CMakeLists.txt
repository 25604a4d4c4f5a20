find_package(GTest REQUIRED)
include(GoogleTest)
# One unit-test binary, one source file per libprobe header, in the header's layer folder
# (tests/unit/<layer>/<header>_test.cpp); tests/unit/cli/ tests apps/common.
file(GLOB_RECURSE UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(unit_tests ${UNIT_SOURCES})
target_link_libraries(unit_tests PRIVATE probe probe_cli GTest::gtest GTest::gtest_main)
# The shared test helpers (unit/*.h), and libprobe's private headers for the tests of internals.
target_include_directories(unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit
  ${PROJECT_SOURCE_DIR}/libprobe/src)
# PROBE_TEST_DATA holds the vendored reference tables (data/README.md); PROBE_SHARED_DIR only the
# real probes, which a package build does not have: tests needing them skip (shared_probe.h).
target_compile_definitions(unit_tests PRIVATE
  PROBE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  PROBE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PROBE_REPO_DATA="${PROJECT_SOURCE_DIR}/data"
  PROBE_EXAMPLE_PROBES="${PROJECT_SOURCE_DIR}/examples/probes")
# Tests needing the plugin find it next to the build's libprobe.
add_dependencies(unit_tests probe_oiio)
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 60)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
# Packaging checks: version agreement with debian/changelog, vendored data against its source.
add_subdirectory(packaging)
# A test helper (not installed): every EXR variant of a probe, for the library run.
add_executable(exr_variants helpers/exr_variants.cpp)
target_link_libraries(exr_variants PRIVATE OpenEXR::OpenEXR)
