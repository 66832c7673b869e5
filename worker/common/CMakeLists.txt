# Small helpers every program uses (whole files, trimmed strings, FNV-1a, the exit codes): the standard
# library only.
add_library(pipeflow_common text_file.cpp)
target_include_directories(pipeflow_common PUBLIC ${PROJECT_SOURCE_DIR}/worker)
