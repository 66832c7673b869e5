# pipeflow_client: the parts of the command-line client that its commands share and the tests link.
# The client links the contract and the scene-file reader, no DEM code.
add_library(pipeflow_client
  connection.cpp
  exit_codes.cpp
  job_table.cpp
  output.cpp
  status_display.cpp)
target_include_directories(pipeflow_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_client PUBLIC pipeflow_proto gRPC::grpc++ CLI11::CLI11)
