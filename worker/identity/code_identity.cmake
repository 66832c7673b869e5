# Writes the code identity into a C++ source: cmake -DSOURCE_ROOT=DIR -DBUILD_SETTINGS=FILE
# -DRELEASE_VERSION=0.1.0 -DOUTPUT=FILE.cpp -P code_identity.cmake (worker/identity/CMakeLists.txt runs
# it at build time).
#
# The identity is RELEASE_VERSION+ and the first 16 hex digits of a SHA-256 over the path and the
# SHA-256 of every covered source (covered_sources.cmake) and over BUILD_SETTINGS (the compiler, its
# flags, the libraries that change rounding). A digest of the sources rather than the git commit: it is
# the same from a tarball as from a clone, it changes with uncommitted edits, and it stays the same when
# only docs, tests, the client or the server change, so their commits do not invalidate stored results.
# OUTPUT is rewritten only when the identity changes, so that a source touched without a change
# recompiles and relinks nothing (the build then runs this script again each time, for milliseconds,
# until the identity next changes).
cmake_minimum_required(VERSION 3.25)
foreach(argument SOURCE_ROOT BUILD_SETTINGS RELEASE_VERSION OUTPUT)
  if(NOT DEFINED ${argument})
    message(FATAL_ERROR "code_identity.cmake needs -D${argument}=...")
  endif()
endforeach()

include(${CMAKE_CURRENT_LIST_DIR}/covered_sources.cmake)
pipeflow_covered_sources(covered ${SOURCE_ROOT})
if(NOT covered)
  message(FATAL_ERROR "no covered source below ${SOURCE_ROOT}")
endif()
# By path as well as by contents, so that a file renamed or moved changes the identity too.
set(manifest "")
foreach(file IN LISTS covered)
  file(SHA256 ${SOURCE_ROOT}/${file} digest)
  string(APPEND manifest "${file} ${digest}\n")
endforeach()
file(SHA256 ${BUILD_SETTINGS} digest)
string(APPEND manifest "build settings ${digest}\n")
string(SHA256 digest "${manifest}")
string(SUBSTRING ${digest} 0 16 digest)
set(CODE_IDENTITY ${RELEASE_VERSION}+${digest})
configure_file(${CMAKE_CURRENT_LIST_DIR}/code_identity.cpp.in ${OUTPUT} @ONLY)
