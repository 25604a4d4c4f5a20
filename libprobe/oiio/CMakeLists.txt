# libprobe-oiio.so: every format OpenImageIO reads or writes, behind probe::FormatPlugin.
# A MODULE (dlopen'ed by libprobe/src/io/oiio_plugin.cpp, never linked), because linking OIIO
# costs ~0.37 s at every process start (docs/architecture.md). It exports one symbol,
# probe_format_plugin_entry; everything else, including the copy of libprobe inside it, is hidden.
find_package(OpenImageIO CONFIG REQUIRED)

# Why: Debian's exported target lists /usr/include/opencv4, which exists only with
# libopencv-dev installed; CMake refuses a non-existent include path (OpenImageIO 2.4.7's
# OpenImageIOTargets.cmake).
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing)
foreach(_dir IN LISTS _oiio_includes)
  if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
    list(APPEND _oiio_existing "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")

file(GLOB PROBE_OIIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(probe_oiio MODULE ${PROBE_OIIO_SOURCES})
target_link_libraries(probe_oiio PRIVATE probe OpenImageIO::OpenImageIO)
set_target_properties(probe_oiio PROPERTIES
  OUTPUT_NAME probe-oiio
  # The loader looks here in a build tree (PROBE_BUILD_PLUGINDIR in libprobe/CMakeLists.txt).
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Why a version script on top of hidden visibility: the static libprobe objects inside the
# module were compiled with default visibility, and std:: template instances are always
# default; the script keeps all of them out of the dynamic symbol table, so the module exports
# only its entry point and never interposes on the host tool's own copy of libprobe.
target_link_options(probe_oiio PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map" "LINKER:--no-undefined")
set_property(TARGET probe_oiio APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
# PROBE_PLUGINDIR is this directory made absolute; install() wants it relative to the prefix.
install(TARGETS probe_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/probe-tools)
