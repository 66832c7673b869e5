# examples/python/ as a user runs it: read_run.py and plot_phi.py on a file of pipeflow-worker run, and
# submit_sweep.py against a real server with a local worker. They run on Debian's python3, for which
# deploy/install-deps.sh installs h5py, matplotlib and grpcio (an interpreter first on PATH, a pyenv
# one say, would not see them); skipped (exit 77) where those are missing.
set(PIPEFLOW_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python 3 that runs the examples/python/ tests")
if(NOT EXISTS "${PIPEFLOW_PYTHON}")
  message(STATUS "No ${PIPEFLOW_PYTHON} (PIPEFLOW_PYTHON): the examples/python/ tests are left out")
  return()
endif()

add_test(NAME python_run_file_examples
  COMMAND ${PIPEFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_file_examples_test.py $<TARGET_FILE:pipeflow-worker>)
# The server starts its local worker from beside itself.
add_test(NAME python_submit_sweep
  COMMAND ${PIPEFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/submit_sweep_test.py $<TARGET_FILE:pipeflow-server>)
set_tests_properties(python_run_file_examples python_submit_sweep PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)  # no __pycache__ in the sources
set_tests_properties(python_run_file_examples PROPERTIES LABELS python)
set_tests_properties(python_submit_sweep PROPERTIES LABELS "python;service")
