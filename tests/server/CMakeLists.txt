# Tests of the server's libraries.
pipeflow_test(server_sweep_test
  SOURCES sweep_test.cpp
  LIBS pipeflow_sweep)
target_compile_definitions(server_sweep_test PRIVATE PIPEFLOW_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

pipeflow_test(server_job_store_test
  SOURCES job_store_test.cpp
  LIBS pipeflow_job_store)

pipeflow_test(server_fits_test
  SOURCES fits_test.cpp
  LIBS pipeflow_fits)

pipeflow_test(server_study_fits_test
  SOURCES study_fits_test.cpp
  LIBS pipeflow_service)

pipeflow_test(server_study_test
  SOURCES study_test.cpp
  LIBS pipeflow_service)

pipeflow_test(server_job_messages_test
  SOURCES job_messages_test.cpp
  LIBS pipeflow_service)

pipeflow_test(server_rpc_status_test
  SOURCES rpc_status_test.cpp
  LIBS pipeflow_service pipeflow_logging)

pipeflow_test(server_coordinator_test
  SOURCES coordinator_test.cpp
  LIBS pipeflow_service)

pipeflow_test(server_live_view_test
  SOURCES live_view_test.cpp
  LIBS pipeflow_service)

pipeflow_test(server_request_checks_test
  SOURCES request_checks_test.cpp
  LIBS pipeflow_requests pipeflow_scene_file)
