cmake_minimum_required(VERSION 3.22)
# The version here is the single source of truth: version.h, --version, man pages and
# debian/changelog are checked against it.
project(probe-tools VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
# OpenColorIO installs its CMake config where find_package cannot see it: Debian 12 puts
# OpenColorIOConfig.cmake directly in /usr/share/cmake/, which CONFIG mode does not search.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# GeographicLib ships no CMake config package on Debian 12, only a find module and a .pc file.
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
# date/tz with the system time-zone database (USE_OS_TZDB: /usr/share/zoneinfo, package tzdata).
find_package(date CONFIG REQUIRED)
# Ceres 2.1 (sky fits in probe-reconstruct): a static imported target (libceres.a) with glog
# on Debian 12, so the tools embed it.
find_package(Ceres REQUIRED)
find_program(POD2MAN pod2man REQUIRED)
find_program(PODCHECKER podchecker)

# Checked builds, each in a build directory of its own (scripts/test.sh, scripts/fuzz.sh); the
# package build uses neither.
# PROBE_SANITIZE: everything (library, tools, tests) with AddressSanitizer and
# UndefinedBehaviorSanitizer; any report stops the process, so the test fails.
option(PROBE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# PROBE_FUZZ: libprobe instrumented for libFuzzer (clang only) and the harnesses of tests/fuzz,
# with ASan and UBSan; the tools, man pages and other tests are not built.
option(PROBE_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
if(PROBE_SANITIZE OR PROBE_FUZZ)
  set(PROBE_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${PROBE_SANITIZERS})
  add_link_options(-fsanitize=address,undefined)
endif()
if(PROBE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PROBE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings, once for every target (library, plugin, tools, tests, benchmarks, fuzz harnesses).
# Third-party headers come from imported targets and /usr/include, which the compiler treats as
# system headers, so -Wpedantic reports only our own code. PROBE_WERROR (scripts/test.sh, hence
# CI) makes any warning fail the build; the package build leaves it off, so a newer compiler's
# new warning cannot break a Debian rebuild.
option(PROBE_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Wall;-Wextra;-Wpedantic>")
if(PROBE_WERROR)
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Werror>")
  # Why: GCC's manual (-fsanitize, GCC 13 wording) warns that sanitizers raise false
  # -Wmaybe-uninitialized reports and advises against -Werror with them; GCC 12 with ASan at -O1
  # reports libstdc++'s own <regex> (probe-sunpos). The warning stays, but is not fatal there.
  if(PROBE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Wno-error=maybe-uninitialized>")
  endif()
endif()

# Where installed tools find their data and the OpenImageIO plugin.
set(PROBE_DATADIR "${CMAKE_INSTALL_FULL_DATADIR}/probe-tools")
set(PROBE_PLUGINDIR "${CMAKE_INSTALL_FULL_LIBDIR}/probe-tools")

add_subdirectory(libprobe)
if(PROBE_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(apps)
add_subdirectory(man)
# The sanitizer build builds what the tests run; the benchmarks are no test.
if(NOT PROBE_SANITIZE)
  add_subdirectory(bench)
endif()
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/probe-tools)
# The batch Makefile (README, "Batch correction"): make -f /usr/share/doc/probe-tools/examples/batch/Makefile
install(FILES examples/batch/Makefile DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/batch)
# The conventions and formulas the tools follow, for users of the package (docs/).
install(FILES docs/conventions.md docs/formulas.md docs/architecture.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
