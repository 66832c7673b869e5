# The DEM core: a library that depends on Eigen alone.
add_library(pipeflow_dem
  dem/errors.cpp
  dem/restitution.cpp
  dem/contact_params.cpp
  dem/texture.cpp
  dem/neighbor_list.cpp
  dem/placement.cpp
  dem/simulation.cpp
  dem/measurements.cpp)
target_include_directories(pipeflow_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_dem PUBLIC Eigen3::Eigen)

add_subdirectory(src)
