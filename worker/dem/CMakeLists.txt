# The DEM core: a library that depends on Eigen and OpenMP (its threads) alone. Its headers are included
# as "dem/...".
add_library(pipeflow_dem
  errors.cpp
  restitution.cpp
  contact_params.cpp
  texture.cpp
  neighbor_list.cpp
  placement.cpp
  derive.cpp
  simulation.cpp
  team.cpp
  kernel_table.cpp
  run.cpp
  measurements.cpp)
pipeflow_room_includes(pipeflow_dem)
target_link_libraries(pipeflow_dem PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
