find_package(GTest REQUIRED)
include(GoogleTest)

# pipeflow_test(NAME SOURCES... LIBS libs... [LABELS labels...] [TIMEOUT seconds]) builds one GoogleTest
# executable and registers its tests; TIMEOUT, for tests that would hang rather than fail, replaces
# the run's --timeout (deploy/test.sh: 900 s).
function(pipeflow_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  # Shared test helpers are included as "support/...".
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  set(timeout "")
  if(ARG_TIMEOUT)
    set(timeout TIMEOUT ${ARG_TIMEOUT})
  endif()
  # LABELS last: an empty value is dropped on the way, which leaves the name alone at the end.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${timeout} LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(dem)
add_subdirectory(flow)
add_subdirectory(install)
if(NOT PIPEFLOW_SERVICE)
  return()  # the core alone: the other tests need the service's parts
endif()
add_subdirectory(scene)
add_subdirectory(runfile)
add_subdirectory(worker)
add_subdirectory(server)
add_subdirectory(identity)
add_subdirectory(logging)
add_subdirectory(service)
add_subdirectory(client)
add_subdirectory(validation)
add_subdirectory(deploy)
add_subdirectory(slurm)
add_subdirectory(python)
