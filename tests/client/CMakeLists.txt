# Tests of the client's output, error display and exit codes (no server needed).
pipeflow_test(client_output_test
  SOURCES output_test.cpp
  LIBS pipeflow_client)

# The figures: files written, and pixels rendered in memory.
pipeflow_test(client_figures_test
  SOURCES figures_test.cpp
  LIBS pipeflow_client)

# pipeflow tradeoff's settings and comparison; the worker's scene preparation checks the scenes.
pipeflow_test(client_tradeoff_test
  SOURCES tradeoff_study_test.cpp
  LIBS pipeflow_tradeoff pipeflow_scene)

# pipeflow plot on a run file of pipeflow-worker run, as a user runs them (no server; the service tests'
# harness, which runs the programs, names it all the same).
pipeflow_test(client_plot_test
  SOURCES plot_command_test.cpp
  LIBS pipeflow_run_file pipeflow_proto gRPC::grpc++)
target_compile_definitions(client_plot_test PRIVATE
  PIPEFLOW_SERVER="$<TARGET_FILE:pipeflow-server>"
  PIPEFLOW_WORKER="$<TARGET_FILE:pipeflow-worker>"
  PIPEFLOW_CLIENT="$<TARGET_FILE:pipeflow>")
add_dependencies(client_plot_test pipeflow-worker pipeflow)

# What the three programs share on their command lines: the message for a mistyped subcommand, the
# server's address with its default port.
pipeflow_test(client_command_line_test
  SOURCES command_line_test.cpp
  LIBS pipeflow_common)

# watch's time left and its display.
pipeflow_test(client_watch_display_test
  SOURCES watch_display_test.cpp
  LIBS pipeflow_client)
