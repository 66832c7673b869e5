# Benchmarks.

# Prepares one timed run from a pipeflow state for both pipeflow and LIGGGHTS (bench/compare_liggghts.sh).
add_executable(pipeflow_state_to_liggghts state_to_liggghts.cpp)
target_link_libraries(pipeflow_state_to_liggghts PRIVATE pipeflow_proto pipeflow_dem CLI11::CLI11)

# The DEM core through its own API (Google Benchmark).
find_package(benchmark CONFIG REQUIRED)
add_executable(pipeflow_bench_core bench_core.cpp)
target_link_libraries(pipeflow_bench_core PRIVATE pipeflow_dem benchmark::benchmark)
