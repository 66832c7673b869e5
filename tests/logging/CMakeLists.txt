# The log setup that pipeflow-server and pipeflow-worker share (worker/logging/).
pipeflow_test(logging_test
  SOURCES logging_test.cpp
  LIBS pipeflow_logging)
