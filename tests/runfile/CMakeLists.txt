# Tests of the run file: its H5MD layout written by a real local run and read back.
pipeflow_test(run_file_test
  SOURCES run_file_test.cpp
  LIBS pipeflow_local_run pipeflow_h5md pipeflow_code_identity HDF5::HDF5)

# The XDMF beside a run file, as ParaView's own XDMF readers see it (bash and Python, a few seconds).
# Skipped, exit 77, where no Python has VTK's XDMF reader or h5dump is missing (deploy/install-deps.sh).
add_test(NAME run_file_xdmf COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/xdmf_test.sh $<TARGET_FILE:pipeflow-worker>)
set_tests_properties(run_file_xdmf PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
