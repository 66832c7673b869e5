# cmake -DIDENTITY_SCRIPT=.../code_identity.cmake -DREPOSITORY=DIR -DSCRATCH=DIR -P code_identity_test.cmake
#
# The identity changes with one byte of any covered source, with a covered file added or renamed and
# with the build settings, and comes back when the change is undone; a change to a file it does not
# cover (docs, tests, the client, the server, the worker's service side) leaves it as it was. The
# scratch tree holds files at the repository's own paths, and the repository classifies them alike.
cmake_minimum_required(VERSION 3.25)

set(covered
    proto/pipeflow/v1/scene.proto
    proto/pipeflow/v1/service.proto
    worker/dem/CMakeLists.txt
    worker/dem/simulation.cpp
    worker/dem/contact_laws.h
    worker/scene/scene_defaults.cpp
    worker/runfile/h5md_writer.cpp
    worker/summary/run_summary.h
    worker/common/fnv1a.h
    worker/src/local_run.cpp
    worker/src/state_scene.h
    worker/src/CMakeLists.txt)
set(uncovered
    README.md
    docs/physics.md
    worker/dem/README.md
    worker/src/serve_command.cpp
    worker/src/job_attempt.cpp
    worker/identity/code_identity.h
    proto/google/rpc/status.proto
    client/main.cpp
    server/job_store.cpp
    tests/dem/test_collisions.cpp
    bench/bench_core.cpp)

# The paths are the repository's, covered or not as they are there: a file renamed in the repository
# must be renamed here, or this test would check a layout that no longer exists.
cmake_path(GET IDENTITY_SCRIPT PARENT_PATH identity_room)
include(${identity_room}/covered_sources.cmake)
pipeflow_covered_sources(covered_in_repository ${REPOSITORY})
foreach(file IN LISTS covered uncovered)
  if(NOT EXISTS ${REPOSITORY}/${file})
    message(FATAL_ERROR "${file} is not in the repository: rename it in this test too")
  endif()
endforeach()
foreach(file IN LISTS covered)
  if(NOT file IN_LIST covered_in_repository)
    message(FATAL_ERROR "${file} is not covered in the repository")
  endif()
endforeach()
foreach(file IN LISTS uncovered)
  if(file IN_LIST covered_in_repository)
    message(FATAL_ERROR "${file} is covered in the repository")
  endif()
endforeach()

set(tree ${SCRATCH}/tree)
set(settings ${SCRATCH}/build_settings.txt)
set(output ${SCRATCH}/code_identity.cpp)
file(REMOVE_RECURSE ${SCRATCH})
foreach(file IN LISTS covered uncovered)
  file(WRITE ${tree}/${file} "the contents of ${file}\n")
endforeach()
file(WRITE ${settings} "compiler GNU 12.2.0\nflags -O3 -DNDEBUG\n")

# The identity code_identity.cmake writes for the tree as it is now.
function(identity_of_tree out)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_ROOT=${tree} -DBUILD_SETTINGS=${settings}
                          -DRELEASE_VERSION=1.2.3 -DOUTPUT=${output} -P ${IDENTITY_SCRIPT}
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "code_identity.cmake failed (${status}): ${errors}")
  endif()
  file(READ ${output} generated)
  if(NOT generated MATCHES "\"(1\\.2\\.3\\+[0-9a-f]+)\"")
    message(FATAL_ERROR "no identity in ${output}:\n${generated}")
  endif()
  set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

# The first byte of `file` in the tree made upper case (its contents begin with "the").
function(change_first_byte file)
  file(READ ${tree}/${file} contents)
  string(SUBSTRING "${contents}" 1 -1 rest)
  file(WRITE ${tree}/${file} "T${rest}")
endfunction()

function(expect_identity expected what)
  identity_of_tree(actual)
  if(NOT actual STREQUAL expected)
    message(FATAL_ERROR "${what}: the identity is ${actual}, expected ${expected}")
  endif()
endfunction()

function(expect_new_identity baseline what)
  identity_of_tree(actual)
  if(actual STREQUAL baseline)
    message(FATAL_ERROR "${what}: the identity stayed ${baseline}")
  endif()
endfunction()

identity_of_tree(baseline)
string(LENGTH "${baseline}" length)
if(NOT baseline MATCHES "^1\\.2\\.3\\+[0-9a-f]+$" OR NOT length EQUAL 22)
  message(FATAL_ERROR "the identity ${baseline} is not the release, + and 16 hex digits")
endif()
expect_identity(${baseline} "run twice")

foreach(file IN LISTS covered)
  file(READ ${tree}/${file} original)
  change_first_byte(${file})
  expect_new_identity(${baseline} "one byte of ${file} changed")
  file(WRITE ${tree}/${file} "${original}")
  expect_identity(${baseline} "${file} changed back")
endforeach()

foreach(file IN LISTS uncovered)
  change_first_byte(${file})
  expect_identity(${baseline} "${file} (not covered) changed")
endforeach()
file(WRITE ${tree}/client/new_command.cpp "a file the identity does not cover\n")
expect_identity(${baseline} "an uncovered file added")

file(WRITE ${tree}/worker/dem/new_kernel.h "a new covered file\n")
identity_of_tree(added)
file(RENAME ${tree}/worker/dem/new_kernel.h ${tree}/worker/dem/renamed_kernel.h)
identity_of_tree(renamed)
if(added STREQUAL baseline OR renamed STREQUAL added OR renamed STREQUAL baseline)
  message(FATAL_ERROR "a covered file added (${added}) and renamed (${renamed}), from ${baseline}")
endif()
file(REMOVE ${tree}/worker/dem/renamed_kernel.h)
expect_identity(${baseline} "the added file removed")

file(APPEND ${settings} "processor aarch64\n")
expect_new_identity(${baseline} "the build settings changed")
