cmake_minimum_required(VERSION 3.25)
project(pipeflow VERSION 0.1.0 LANGUAGES CXX)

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
# OFF: the DEM core alone (pipeflow_dem, its tests and its CMake package), which needs Eigen and the
# compiler's OpenMP, none of the service's gRPC, protobuf, SQLite, HDF5, CLI11 or PLplot.
option(PIPEFLOW_SERVICE "Build the service: pipeflow-server, pipeflow-worker and the pipeflow client" ON)
include(CMakeDependentOption)
cmake_dependent_option(PIPEFLOW_MAN_PAGES "Generate the programs' man pages from their --help with help2man" ON
                       PIPEFLOW_SERVICE OFF)
# Sanitized builds, each in a build directory of its own (deploy/test.sh --sanitize, --fuzz).
option(PIPEFLOW_SANITIZE "Build every target with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PIPEFLOW_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only), sanitized as PIPEFLOW_SANITIZE" OFF)
if(PIPEFLOW_SANITIZE OR PIPEFLOW_FUZZ)
  # Undefined behaviour stops the program, so that a test or a fuzzer fails on it rather than printing.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PIPEFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PIPEFLOW_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for the fuzzer in every library it drives
endif()

find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)  # GCC's libgomp; with clang (tests/fuzz) LLVM's libomp
if(PIPEFLOW_SERVICE)
  enable_language(C)  # FindHDF5 needs it
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(CLI11 CONFIG REQUIRED)
  find_package(SQLite3 REQUIRED)
  find_package(spdlog CONFIG REQUIRED)  # the log lines of server and worker (worker/logging/)
  # PLplot's CMake package refers to files Debian splits into other packages; its pkg-config file works.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
elseif(PIPEFLOW_FUZZ)
  message(FATAL_ERROR "PIPEFLOW_FUZZ needs PIPEFLOW_SERVICE=ON")
endif()
include(GNUInstallDirs)

if(PIPEFLOW_SERVICE)
  add_subdirectory(proto)
endif()
add_subdirectory(worker)
if(PIPEFLOW_SERVICE)
  add_subdirectory(server)
  add_subdirectory(client)
endif()
# What `cmake --install` puts where, the CMake package pipeflow, the man pages and the .deb packages.
include(cmake/install.cmake)

if(PIPEFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PIPEFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(PIPEFLOW_BUILD_BENCH AND PIPEFLOW_SERVICE)
  add_subdirectory(bench)
endif()
