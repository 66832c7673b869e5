cmake_minimum_required(VERSION 3.25)
# C is among the languages because FindHDF5 needs it.
project(pipeflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)
# The release version (PROJECT_VERSION) and the code identity reach the code through
# pipeflow_code_identity (worker/identity/), not a compile definition that would recompile everything.

option(PIPEFLOW_BUILD_TESTS "Build the tests" ON)
option(PIPEFLOW_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
# PLplot's CMake package refers to files Debian splits into other packages; its pkg-config file works.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

add_subdirectory(proto)
add_subdirectory(worker)
add_subdirectory(server)
add_subdirectory(client)

if(PIPEFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PIPEFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
