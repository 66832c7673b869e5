# Small helpers every program uses (whole files, token files, trimmed strings, FNV-1a, the exit codes, the
# message for a mistyped subcommand, the server's address, a time left as H:MM:SS, a value to six digits,
# job and sweep ids): the standard library only, but for command_line.h, a header for the programs' command
# lines, which link CLI11.
add_library(pipeflow_common text_file.cpp token_file.cpp unknown_command.cpp server_address.cpp)
pipeflow_room_includes(pipeflow_common)
