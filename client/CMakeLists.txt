# pipeflow, the command-line client, and pipeflow_client, its parts that the tests link. The client
# links the contract, the scene-file and run-file readers, the run summary's text and PLplot, no DEM code;
# `tradeoff` runs the library pipeflow_tradeoff (tradeoff/).
add_library(pipeflow_client
  connection.cpp
  exit_codes.cpp
  figures.cpp
  job_table.cpp
  naming.cpp
  output.cpp
  result_download.cpp
  status_display.cpp
  study_output.cpp
  watch_display.cpp)
# GCC 12 warns of an overlapping memcpy in std::string's replace, inlined into CLI11's header-only
# Formatter where output.cpp compiles it: a false positive (GCC bug 105329).
set_source_files_properties(output.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
target_include_directories(pipeflow_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_client PUBLIC pipeflow_proto pipeflow_scene_file pipeflow_run_file pipeflow_common
                                             gRPC::grpc++ CLI11::CLI11 PRIVATE PkgConfig::PLPLOT)

add_executable(pipeflow
  main.cpp
  submit.cpp
  sweep.cpp
  jobs.cpp
  sweeps.cpp
  show.cpp
  delete.cpp
  cancel.cpp
  retry.cpp
  get.cpp
  study.cpp
  watch.cpp
  ping.cpp
  plot.cpp
  tradeoff.cpp)
target_link_libraries(pipeflow PRIVATE pipeflow_client pipeflow_tradeoff pipeflow_scene_file pipeflow_summary
                                       pipeflow_code_identity)
set_target_properties(pipeflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_subdirectory(tradeoff)
