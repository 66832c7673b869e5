# Tests of the server's libraries.
pipeflow_test(server_job_store_test
  SOURCES job_store_test.cpp
  LIBS pipeflow_job_store)
