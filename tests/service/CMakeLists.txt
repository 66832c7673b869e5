# A test that runs real pipeflow-server, pipeflow-worker and pipeflow processes, named to it by
# PIPEFLOW_SERVER, PIPEFLOW_WORKER and PIPEFLOW_CLIENT, and built after them.
function(pipeflow_process_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  pipeflow_test(${name} SOURCES ${ARG_SOURCES} LIBS ${ARG_LIBS} LABELS ${ARG_LABELS})
  target_compile_definitions(${name} PRIVATE
    PIPEFLOW_SERVER="$<TARGET_FILE:pipeflow-server>"
    PIPEFLOW_WORKER="$<TARGET_FILE:pipeflow-worker>"
    PIPEFLOW_CLIENT="$<TARGET_FILE:pipeflow>")
  add_dependencies(${name} pipeflow-server pipeflow-worker pipeflow)
endfunction()

# The service end to end: a real pipeflow-server and real pipeflow-worker processes on loopback.
pipeflow_process_test(service_test
  SOURCES service_test.cpp
  LIBS pipeflow_job_store pipeflow_h5md pipeflow_scene_file pipeflow_common pipeflow_proto pipeflow_code_identity
       HDF5::HDF5
  LABELS service)
target_compile_definitions(service_test PRIVATE PIPEFLOW_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# The pipeflow command as a user runs it, against real pipeflow-server and pipeflow-worker processes.
pipeflow_process_test(service_cli_test SOURCES cli_test.cpp LIBS pipeflow_proto LABELS service)

# The soak (minutes): clients and workers under load, memory flat. Left out of deploy/test.sh's default.
pipeflow_process_test(service_soak_test SOURCES soak_test.cpp LIBS pipeflow_scene_file pipeflow_proto LABELS soak)

# The kill loop (bash, a few minutes): kill -9 of the server and the workers at random while a sweep runs;
# nothing lost or doubled. Label soak, with the soak; KILL_LOOP_ITERATIONS for its length (default 30).
add_test(NAME service_kill_loop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_loop.sh
    $<TARGET_FILE:pipeflow-server> $<TARGET_FILE:pipeflow-worker> $<TARGET_FILE:pipeflow>)
# Two workers and a server share the cores with the tests beside it.
set_tests_properties(service_kill_loop PROPERTIES LABELS soak SKIP_RETURN_CODE 77 TIMEOUT 900 PROCESSORS 2)

# pipeflow-server --http: the status page's JSON, its refusals and its token (bash, curl and jq; about
# half a minute). Exit 77 without curl or jq.
add_test(NAME service_status_page
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/status_page_test.sh $<TARGET_FILE:pipeflow-server> $<TARGET_FILE:pipeflow>)
set_tests_properties(service_status_page PROPERTIES LABELS service SKIP_RETURN_CODE 77 TIMEOUT 180 PROCESSORS 2)

# The status page in headless Chromium: a running job's progress and diagrams in the dumped DOM, rising
# between two dumps; the token from the URL's fragment (bash, about half a minute). Exit 77 without chromium.
add_test(NAME service_status_page_browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/status_page_browser_test.sh
    $<TARGET_FILE:pipeflow-server> $<TARGET_FILE:pipeflow>)
set_tests_properties(service_status_page_browser PROPERTIES LABELS service SKIP_RETURN_CODE 77 TIMEOUT 180 PROCESSORS 2)

# The log lines of the server and its local workers: time, level, component, --log-level, rotation.
pipeflow_process_test(service_logs_test SOURCES logs_test.cpp LIBS pipeflow_proto LABELS service)
