# The run summary (v1::RunSummary) for people and as JSON: pipeflow-worker run and pipeflow show print it.
add_library(pipeflow_summary run_summary.cpp)
target_include_directories(pipeflow_summary PUBLIC ${PROJECT_SOURCE_DIR}/worker)
target_link_libraries(pipeflow_summary PUBLIC pipeflow_proto)
