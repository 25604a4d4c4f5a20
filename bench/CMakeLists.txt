# Benchmarks (not tests): see bench/README.md and bench/run.sh.
add_executable(probe_pass probe_pass.cpp)
target_link_libraries(probe_pass PRIVATE probe)
add_executable(make_probe make_probe.cpp)
target_link_libraries(make_probe PRIVATE probe)
# The memory of the environment sampling tables (bench/run-render.sh).
add_executable(env_tables render/env_tables.cpp)
target_link_libraries(env_tables PRIVATE probe)
