# The code identity (code_identity.h): generated at build time by code_identity.cmake from the contents
# of the covered sources (covered_sources.cmake), into code_identity.cpp in the build tree. A source
# file and not a compile definition, so that a new identity recompiles one file, not the whole tree.
# A digest of the sources and not the git commit: it is the same from a tarball, it changes with
# uncommitted edits, and edits to docs, tests or the client leave it (and stored results) as they are.
include(covered_sources.cmake)
pipeflow_covered_sources(covered ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS)
list(TRANSFORM covered PREPEND ${PROJECT_SOURCE_DIR}/)

# What changes the numbers besides the sources: the compiler, its flags (the global ones and the build
# type's), the target processor, and the libraries whose code is compiled into the core (Eigen) or into
# the scene hash (protobuf's serialization). Rewritten only when it changes.
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
get_directory_property(global_options DIRECTORY ${PROJECT_SOURCE_DIR} COMPILE_OPTIONS)
string(JOIN " " flags ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type}} ${global_options})
set(build_settings ${CMAKE_CURRENT_BINARY_DIR}/build_settings.txt)
file(CONFIGURE OUTPUT ${build_settings} CONTENT "\
compiler ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}
flags ${flags}
standard C++${CMAKE_CXX_STANDARD}
processor ${CMAKE_SYSTEM_PROCESSOR}
eigen ${Eigen3_VERSION}
protobuf ${Protobuf_VERSION}
")

set(generated ${CMAKE_CURRENT_BINARY_DIR}/code_identity.cpp)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_ROOT=${PROJECT_SOURCE_DIR} -DBUILD_SETTINGS=${build_settings}
          -DRELEASE_VERSION=${PROJECT_VERSION} -DOUTPUT=${generated}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/code_identity.cmake
  DEPENDS ${covered} ${build_settings} code_identity.cmake covered_sources.cmake code_identity.cpp.in
  COMMENT "Checking the code identity against the sources that compute a trajectory"
  VERBATIM)

add_library(pipeflow_code_identity ${generated})
pipeflow_room_includes(pipeflow_code_identity)
