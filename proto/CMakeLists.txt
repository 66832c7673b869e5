# The one contract: generated C++ for every message and service under pipeflow/v1, and the gRPC stubs
# of its services, and json_mapping.cpp, the one JSON shape every program writes them in. google/rpc/
# holds the standard error-detail messages the services attach to errors.
add_library(pipeflow_proto
  pipeflow/v1/scene.proto
  pipeflow/v1/service.proto
  pipeflow/v1/run_state.proto
  pipeflow/v1/tradeoff.proto
  google/rpc/status.proto
  google/rpc/error_details.proto
  pipeflow/v1/json_mapping.cpp)
target_link_libraries(pipeflow_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# limits.h beside the .proto files: the contract's size limits, for the server and the worker
target_include_directories(pipeflow_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET pipeflow_proto IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Stubs for the services only (CMake 3.25's protobuf_generate with TARGET takes every .proto of the
# target, so the gRPC outputs are added by hand).
protobuf_generate(LANGUAGE grpc OUT_VAR service_stubs
                  PROTOS pipeflow/v1/service.proto
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_sources(pipeflow_proto PRIVATE ${service_stubs})
