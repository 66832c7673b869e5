# Small helpers every program uses (whole files, token files, trimmed strings, FNV-1a, the exit codes):
# the standard library only.
add_library(pipeflow_common text_file.cpp token_file.cpp)
pipeflow_room_includes(pipeflow_common)
