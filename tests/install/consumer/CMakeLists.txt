# A project outside the pipeflow tree that uses the installed DEM core, as README "Install" shows:
# configured by tests/install/consumer_test.sh with CMAKE_PREFIX_PATH at an installed tree.
cmake_minimum_required(VERSION 3.25)
project(pipeflow_consumer LANGUAGES CXX)

# The version the test installed: find_package checks it against pipeflowConfigVersion.cmake.
set(PIPEFLOW_VERSION_WANTED "" CACHE STRING "Version of pipeflow to ask find_package for")
find_package(pipeflow ${PIPEFLOW_VERSION_WANTED} REQUIRED)

add_executable(pipeflow_consumer main.cpp)
target_link_libraries(pipeflow_consumer PRIVATE pipeflow::dem)
