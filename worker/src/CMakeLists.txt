# pipeflow-worker and its libraries (scene loading, HDF5 output).

# Scene and sweep files and --set overrides: protobuf reflection only, no DEM code (the client uses it).
add_library(pipeflow_scene_file
  scene_error.cpp
  scene_file.cpp)
target_include_directories(pipeflow_scene_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_scene_file PUBLIC pipeflow_proto)

# The scene's defaults, validation and translation into dem::SceneSpec.
add_library(pipeflow_scene
  scene_defaults.cpp
  scene_validation.cpp
  scene_preparation.cpp
  derived_values.cpp)
target_include_directories(pipeflow_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_scene PUBLIC pipeflow_scene_file pipeflow_dem)

# Reading a run file back: HDF5 only, no DEM code (the client's plots use it).
add_library(pipeflow_run_file run_file.cpp)
target_include_directories(pipeflow_run_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_run_file PRIVATE HDF5::HDF5)

# The run file: H5MD 1.1 written from observers on the time loop.
add_library(pipeflow_h5md h5md_writer.cpp)
target_include_directories(pipeflow_h5md PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_h5md PUBLIC pipeflow_scene pipeflow_run_file PRIVATE HDF5::HDF5)

# One local run of a prepared scene: progress, output file, summary, saved state.
add_library(pipeflow_local_run
  local_run.cpp
  progress_bar.cpp
  run_summary.cpp
  state_file.cpp)
target_include_directories(pipeflow_local_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_local_run PUBLIC pipeflow_scene PRIVATE pipeflow_h5md)

add_executable(pipeflow-worker
  main.cpp
  run_command.cpp
  serve_command.cpp
  service_connection.cpp
  job_attempt.cpp)
target_link_libraries(pipeflow-worker PRIVATE pipeflow_local_run CLI11::CLI11)
set_target_properties(pipeflow-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
