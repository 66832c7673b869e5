# `cmake --install BUILD --prefix P`: the three programs in bin/, their man pages in share/man/man1/,
# the contract's .proto files in share/pipeflow/proto/, and the DEM core (lib/libpipeflow_dem.a with
# its public headers in include/pipeflow/dem/) with the CMake package pipeflow, whose imported target
# pipeflow::dem a program outside this tree links (tests/install/consumer/). Two components, one .deb
# each from `cpack -G DEB`: `programs` (pipeflow) and `development` (pipeflow-dev: the core's library,
# headers and CMake package). The rules for the core live here, not in worker/dem/CMakeLists.txt,
# because that file is part of the code identity (worker/identity/covered_sources.cmake) and an install
# rule changes no trajectory.
include(CMakePackageConfigHelpers)

set(PIPEFLOW_CMAKE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pipeflow)

# The core's public headers (worker/dem/README.md, "Public"), included as "dem/..." from
# include/pipeflow/, the root that pipeflow::dem exports.
set_target_properties(pipeflow_dem PROPERTIES EXPORT_NAME dem)
# Its headers are C++20: a program that links pipeflow::dem compiles as C++20 at least.
target_compile_features(pipeflow_dem PUBLIC cxx_std_20)
install(TARGETS pipeflow_dem EXPORT pipeflowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pipeflow)
set(dem_public_headers
    scene_spec.h contact_params.h restitution.h limits.h simulation.h saved_state.h contact_laws.h lanes.h
    observer.h measurements.h texture.h placement.h neighbor_list.h bead_grid.h cell_grid.h errors.h
    random.h)
list(TRANSFORM dem_public_headers PREPEND ${PROJECT_SOURCE_DIR}/worker/dem/)
install(FILES ${dem_public_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pipeflow/dem COMPONENT development)

install(EXPORT pipeflowTargets NAMESPACE pipeflow:: DESTINATION ${PIPEFLOW_CMAKE_PACKAGE_DIR}
        COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/pipeflowConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/pipeflowConfig.cmake
                              INSTALL_DESTINATION ${PIPEFLOW_CMAKE_PACKAGE_DIR})
# Before 1.0 a minor release may change the core's API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pipeflowConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pipeflowConfig.cmake ${PROJECT_BINARY_DIR}/pipeflowConfigVersion.cmake
        DESTINATION ${PIPEFLOW_CMAKE_PACKAGE_DIR} COMPONENT development)

if(PIPEFLOW_SERVICE)
  install(TARGETS pipeflow pipeflow-server pipeflow-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          COMPONENT programs)
  # The contract as sources, for clients in other languages (examples/python/ generates its stubs so).
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pipeflow/proto
          COMPONENT programs FILES_MATCHING PATTERN "*.proto")
endif()
if(PIPEFLOW_MAN_PAGES)
  include(${CMAKE_CURRENT_LIST_DIR}/man_pages.cmake)
endif()

# `cpack -G DEB` in the build directory: pipeflow_VERSION_ARCH.deb and pipeflow-dev_VERSION_ARCH.deb,
# installing into /usr. The programs' dependencies are the Debian packages of the libraries they link
# (dpkg-shlibdeps, from dpkg-dev); the library's are what a program that links it needs to compile.
set(PIPEFLOW_DEB_MAINTAINER "pipeflow maintainers <maintainers@pipeflow.invalid>"
    CACHE STRING "Maintainer field of the .deb packages")
set(CPACK_PACKAGE_NAME pipeflow)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${PIPEFLOW_DEB_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PROGRAMS_PACKAGE_NAME pipeflow)
# Descriptions: the first line is the summary, the rest the long text, which CPack indents.
set(CPACK_DEBIAN_PROGRAMS_DESCRIPTION "DEM simulations of granular flow in vertical pipes
pipeflow-server queues simulation jobs and stores their results, pipeflow-worker
runs them (or one scene on this machine), and the pipeflow client submits scenes
and sweeps and queries the studies.")
set(CPACK_DEBIAN_PROGRAMS_PACKAGE_SHLIBDEPS ON)
# PLplot opens its cairo driver (the client's PNG and SVG figures, client/figures.cpp) at run time, where
# dpkg-shlibdeps does not see it.
set(CPACK_DEBIAN_PROGRAMS_PACKAGE_DEPENDS plplot-driver-cairo)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME pipeflow-dev)
set(CPACK_DEBIAN_DEVELOPMENT_DESCRIPTION "DEM core of pipeflow: static library, headers, CMake package
The DEM core of pipeflow (spheres in a periodic vertical pipe) for programs of
one's own: find_package(pipeflow) and the imported target pipeflow::dem.")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4)")
include(CPack)
