# The one contract: generated C++ for every message and service under pipeflow/v1.
add_library(pipeflow_proto pipeflow/v1/scene.proto)
target_link_libraries(pipeflow_proto PUBLIC protobuf::libprotobuf)
target_include_directories(pipeflow_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET pipeflow_proto IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
