# The sources the code identity is a digest of (code_identity.cmake), shared by the build, which
# regenerates the identity when one of them changes, and the script, which hashes them.
#
# Covered: what computes a trajectory or shapes the stored result. The DEM core, the scene's defaults,
# validation and preparation, the run file, the summary and the helpers they share, each with its build
# file (a target's own compile options change rounding too); the local run that assembles them (its
# library pipeflow_local_run, built by worker/src/CMakeLists.txt); the contract, whose messages are the
# scenes and the summary. Left out: docs, tests, benchmarks, the client, the server and the worker's
# service side, which cannot change a trajectory.

# pipeflow_covered_sources(OUT ROOT [CONFIGURE_DEPENDS]): the covered files below ROOT, relative to it,
# sorted. CONFIGURE_DEPENDS (at configure time) makes the build notice a covered file added or removed.
function(pipeflow_covered_sources out root)
  set(patterns
      proto/pipeflow/v1/*.proto
      worker/src/local_run.h worker/src/local_run.cpp
      worker/src/progress_bar.h worker/src/progress_bar.cpp
      worker/src/state_scene.h worker/src/state_scene.cpp
      worker/src/CMakeLists.txt)
  foreach(room dem scene runfile summary common)
    list(APPEND patterns worker/${room}/*.h worker/${room}/*.cpp worker/${room}/CMakeLists.txt)
  endforeach()
  list(TRANSFORM patterns PREPEND ${root}/)
  file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE ${root} ${ARGN} ${patterns})
  list(SORT files)
  set(${out} ${files} PARENT_SCOPE)
endfunction()
