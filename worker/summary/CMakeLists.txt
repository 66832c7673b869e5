# The run summary (v1::RunSummary) for people: pipeflow-worker run and pipeflow show print it.
add_library(pipeflow_summary run_summary.cpp)
pipeflow_room_includes(pipeflow_summary)
target_link_libraries(pipeflow_summary PUBLIC pipeflow_proto)
