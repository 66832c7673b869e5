# pipeflow_tradeoff: the engine of `pipeflow tradeoff`. The settings, their scenes and the comparison
# (tradeoff_study, no service calls), and running them as ordinary jobs through the public RPCs
# (tradeoff_run), on the client's connection; the server has no part in it beyond its queue.
add_library(pipeflow_tradeoff
  tradeoff_run.cpp
  tradeoff_study.cpp)
target_include_directories(pipeflow_tradeoff PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_tradeoff PUBLIC pipeflow_client pipeflow_proto PRIVATE pipeflow_run_file)
