# Tests of the worker: its summary, the examples and the command line.
pipeflow_test(worker_summary_test
  SOURCES run_summary_test.cpp
  LIBS pipeflow_summary)

pipeflow_test(worker_thread_chooser_test
  SOURCES thread_chooser_test.cpp
  LIBS pipeflow_local_run)

pipeflow_test(worker_examples_test
  SOURCES examples_test.cpp
  LIBS pipeflow_local_run pipeflow_h5md)
target_compile_definitions(worker_examples_test PRIVATE PIPEFLOW_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Runs the real executable: exit codes, messages, the summary, --save-scene, a signal and --resume.
pipeflow_test(worker_cli_test
  SOURCES cli_test.cpp
  LIBS pipeflow_h5md pipeflow_scene HDF5::HDF5)
add_dependencies(worker_cli_test pipeflow-worker)
target_compile_definitions(worker_cli_test PRIVATE PIPEFLOW_WORKER="$<TARGET_FILE:pipeflow-worker>"
                                                   PIPEFLOW_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Exact restart from checkpoints, compared dataset by dataset with the run that did not stop.
pipeflow_test(worker_restart_test
  SOURCES restart_test.cpp
  LIBS pipeflow_local_run pipeflow_h5md pipeflow_scene pipeflow_code_identity HDF5::HDF5)
target_compile_definitions(worker_restart_test PRIVATE PIPEFLOW_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
