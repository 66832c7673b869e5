# The log lines of pipeflow-server and pipeflow-worker serve (spdlog): one setup both programs share.
add_library(pipeflow_logging logging.cpp)
pipeflow_room_includes(pipeflow_logging)
target_link_libraries(pipeflow_logging PUBLIC spdlog::spdlog)
