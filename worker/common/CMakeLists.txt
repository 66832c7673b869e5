# Small helpers every program uses (whole files, token files, trimmed strings, FNV-1a, the exit codes, the
# message for a mistyped subcommand): the standard library only, but for cli_unknown_command.h, a header
# for the mains, which link CLI11.
add_library(pipeflow_common text_file.cpp token_file.cpp unknown_command.cpp)
pipeflow_room_includes(pipeflow_common)
