# Shared CLI layer (option parsing, error → exit status, diagnostics); not part of libprobe,
# which never prints.
add_library(probe_cli STATIC common/tool.cpp common/progress_bar.cpp)
target_include_directories(probe_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(probe_cli PUBLIC probe CLI11::CLI11)

set(PROBE_TOOLS "" CACHE INTERNAL "")
function(probe_tool name)
  add_executable(${name} ${name}/main.cpp)
  target_link_libraries(${name} PRIVATE probe_cli)
  add_dependencies(${name} probe_oiio)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set(PROBE_TOOLS ${PROBE_TOOLS} ${name} CACHE INTERNAL "")
endfunction()

probe_tool(probe-convert)
probe_tool(probe-range)
probe_tool(probe-sky)
probe_tool(probe-sunpos)
probe_tool(probe-sun-extract)
probe_tool(probe-compensate)
probe_tool(probe-reconstruct)
probe_tool(probe-render-sphere)
probe_tool(probe-export)
target_link_libraries(probe-reconstruct PRIVATE Ceres::ceres)  # glog, initialised in its main
