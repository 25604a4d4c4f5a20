# libprobe: the library every tool is a thin main over. Static, not installed.
# One folder a layer, the same in include/probe/ and src/ (docs/architecture.md).
file(GLOB_RECURSE PROBE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
configure_file(include/probe/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/probe/version.h @ONLY)
add_library(probe STATIC ${PROBE_SOURCES})
target_include_directories(probe PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include)
# src/ too: the private headers are named by their layer ("io/exr_core_reader.h").
target_include_directories(probe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probe PUBLIC Imath::Imath OpenEXR::OpenEXR nlohmann_json::nlohmann_json
  Threads::Threads ${CMAKE_DL_LIBS} PkgConfig::OCIO OpenEXR::OpenEXRCore PkgConfig::DEFLATE
  PkgConfig::GEOGRAPHICLIB date::date-tz)
# Ceres for the sky fit (src/reconstruct/sky_fit.cpp): PRIVATE keeps its headers out of the interface; users of
# the static library still link it.
target_link_libraries(probe PRIVATE Ceres::ceres)
target_compile_definitions(probe PRIVATE
  PROBE_DATADIR="${PROBE_DATADIR}" PROBE_PLUGINDIR="${PROBE_PLUGINDIR}"
  PROBE_BUILD_PLUGINDIR="${CMAKE_CURRENT_BINARY_DIR}/oiio"
  PROBE_SOURCE_DATADIR="${PROJECT_SOURCE_DIR}/data"
  # An executable inside this tree uses the tree copies above; any other the installed ones
  # (src/core/data_paths.h).
  PROBE_BUILD_ROOT="${CMAKE_BINARY_DIR}")

# The OpenImageIO + OpenColorIO plugin: loaded with dlopen only when a tool needs a format
# other than EXR / RGBE / PFM, or writes a preview, because linking OIIO costs ~0.37 s at every
# process start (docs/architecture.md).
add_subdirectory(oiio)
