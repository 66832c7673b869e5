# pipeflow-worker and the library of its local runs.

# One local run of a prepared scene: progress, output file, summary, saved state.
add_library(pipeflow_local_run
  local_run.cpp
  progress_bar.cpp
  state_scene.cpp
  thread_chooser.cpp)
target_include_directories(pipeflow_local_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_local_run PUBLIC pipeflow_scene PRIVATE pipeflow_h5md pipeflow_code_identity pipeflow_common)

add_executable(pipeflow-worker
  main.cpp
  run_command.cpp
  serve_command.cpp
  stop_signals.cpp
  service_connection.cpp
  job_attempt.cpp
  xdmf_command.cpp)
target_link_libraries(pipeflow-worker PRIVATE pipeflow_local_run pipeflow_h5md pipeflow_summary pipeflow_common
                                              pipeflow_logging pipeflow_code_identity CLI11::CLI11)
set_target_properties(pipeflow-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
