# libFuzzer harnesses (PROBE_FUZZ=ON, clang): one per parser, tests/fuzz/<name>_fuzz.cpp, each
# with its seed corpus in corpus/<name>/. scripts/fuzz.sh builds and runs them; the ctest
# entries here run each harness once over its corpus (the seeds and every past finding), so a
# regression fails the suite without fuzzing.
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
add_custom_target(fuzz_harnesses)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(harness ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${harness})
  add_executable(${harness} ${src})
  target_link_libraries(${harness} PRIVATE probe)
  # exr_core_reader.h is private to libprobe.
  target_include_directories(${harness} PRIVATE ${PROJECT_SOURCE_DIR}/libprobe/src)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_harnesses ${harness})
  add_test(NAME fuzz.${name}.corpus
           COMMAND ${harness} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endforeach()
