# The service's server side.

# The SQLite job queue: sweeps, jobs and their attempts. It links SQLite alone (no gRPC, no DEM).
add_library(pipeflow_job_store sqlite.cpp job_store.cpp)
target_include_directories(pipeflow_job_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_job_store PUBLIC SQLite::SQLite3)

# Sweeps: reading a sweep file, expanding it into validated scenes, and the canonical scene hash.
add_library(pipeflow_sweep sweep.cpp)
target_include_directories(pipeflow_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_sweep PUBLIC pipeflow_scene pipeflow_proto)
