# Benchmarks.

# Prepares one timed run from a pipeflow state for both pipeflow and LIGGGHTS (bench/compare_liggghts.sh);
# it reads scenes as pipeflow-worker does (pipeflow_scene: pipeflow_proto and pipeflow_dem).
add_executable(pipeflow_state_to_liggghts state_to_liggghts.cpp)
target_link_libraries(pipeflow_state_to_liggghts PRIVATE pipeflow_scene CLI11::CLI11)

# The DEM core through its own API (Google Benchmark).
find_package(benchmark CONFIG REQUIRED)
add_executable(pipeflow_bench_core bench_core.cpp)
target_link_libraries(pipeflow_bench_core PRIVATE pipeflow_dem pipeflow_common benchmark::benchmark OpenMP::OpenMP_CXX)

# A quick check that converter, worker and the LIGGGHTS and LAMMPS inputs fit together: pipeflow's half
# always; each peer's half is skipped (exit 77) where that peer is not installed, as it is only with
# `deploy/install-deps.sh --bench`, so that a skip shows in ctest's summary.
foreach(part pipeflow liggghts lammps)
  add_test(NAME bench_smoke_${part}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh $<TARGET_FILE:pipeflow_state_to_liggghts>
                   $<TARGET_FILE:pipeflow-worker> ${CMAKE_CURRENT_BINARY_DIR}/smoke-${part} ${part})
  set_tests_properties(bench_smoke_${part} PROPERTIES LABELS bench SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

# What the service adds to a job's wall time (bench/service_overhead.sh), quickly: a 0.1 m scene for 0.02 s
# standalone and through a local server and worker, and the script's table comes out whole (a few seconds).
add_test(NAME bench_smoke_service
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/service_overhead.sh --smoke --bin $<TARGET_FILE_DIR:pipeflow-worker>
                 --work ${CMAKE_CURRENT_BINARY_DIR}/smoke-service)
set_tests_properties(bench_smoke_service PROPERTIES LABELS bench TIMEOUT 60)

# The job queue's claim-and-complete throughput on a database file (Google Benchmark).
add_executable(pipeflow_bench_job_store bench_job_store.cpp)
target_link_libraries(pipeflow_bench_job_store PRIVATE pipeflow_job_store benchmark::benchmark)

# The service's throughput with no-op jobs: Claim and Upload over gRPC against an in-process server.
add_executable(pipeflow_bench_service bench_service.cpp)
target_link_libraries(pipeflow_bench_service PRIVATE pipeflow_service pipeflow_common benchmark::benchmark)

# The core's cost per particle-step, set-up time and memory from 1e3 to 1e6 spheres, in long and in wide
# pipes; it draws its figure with the client's PLplot figures (pipeflow_client).
add_executable(pipeflow_bench_scaling bench_scaling.cpp)
target_link_libraries(pipeflow_bench_scaling PRIVATE pipeflow_dem pipeflow_client CLI11::CLI11)

# ns per particle-step with each physical effect switched off in turn, from the same state.
add_executable(pipeflow_bench_effects bench_effects.cpp)
target_link_libraries(pipeflow_bench_effects PRIVATE pipeflow_dem CLI11::CLI11)

# ns per particle-step from saved states (a jammed packing against a flowing one), with their contacts
# per sphere and steps per rebuild; it reads scenes as pipeflow-worker does (pipeflow_scene).
add_executable(pipeflow_bench_states bench_states.cpp)
target_link_libraries(pipeflow_bench_states PRIVATE pipeflow_scene CLI11::CLI11)
