# A project outside the pipeflow tree that uses the installed DEM core, as README "Install" shows:
# configured by tests/install/consumer_test.sh with CMAKE_PREFIX_PATH at an installed tree.
cmake_minimum_required(VERSION 3.25)
project(pipeflow_consumer LANGUAGES CXX)

# The version the test installed: find_package checks it against pipeflowConfigVersion.cmake.
set(PIPEFLOW_VERSION_WANTED "" CACHE STRING "Version of pipeflow to ask find_package for")
find_package(pipeflow ${PIPEFLOW_VERSION_WANTED} REQUIRED)

# Every installed header, included once: they need no header that was left out (the core's internal ones).
get_target_property(include_roots pipeflow::dem INTERFACE_INCLUDE_DIRECTORIES)
list(GET include_roots 0 include_root)
file(GLOB headers RELATIVE ${include_root} ${include_root}/dem/*.h)
list(TRANSFORM headers REPLACE "(.+)" "#include \"\\1\"")
list(JOIN headers "\n" includes)
file(CONFIGURE OUTPUT all_headers.cpp CONTENT "${includes}\n")

add_executable(pipeflow_consumer main.cpp ${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp)
target_link_libraries(pipeflow_consumer PRIVATE pipeflow::dem)
