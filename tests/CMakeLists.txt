find_package(GTest REQUIRED)
include(GoogleTest)

# pipeflow_test(NAME SOURCES... LIBS libs...) builds one GoogleTest executable and registers its tests.
function(pipeflow_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  # Shared test helpers are included as "support/...".
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(dem)
add_subdirectory(scene)
add_subdirectory(runfile)
add_subdirectory(worker)
add_subdirectory(server)
add_subdirectory(identity)
add_subdirectory(service)
add_subdirectory(client)
add_subdirectory(validation)
add_subdirectory(deploy)
add_subdirectory(slurm)
