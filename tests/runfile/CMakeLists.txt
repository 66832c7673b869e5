# Tests of the run file: its H5MD layout written by a real local run and read back.
pipeflow_test(run_file_test
  SOURCES run_file_test.cpp
  LIBS pipeflow_local_run pipeflow_h5md pipeflow_code_identity HDF5::HDF5)
