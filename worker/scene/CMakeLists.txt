# Scenes, used by all three programs.

# Scene and sweep files and --set overrides: protobuf reflection only, no DEM code (the client uses it).
add_library(pipeflow_scene_file
  scene_error.cpp
  scene_file.cpp)
pipeflow_room_includes(pipeflow_scene_file)
target_link_libraries(pipeflow_scene_file PUBLIC pipeflow_proto PRIVATE pipeflow_common)

# The scene's defaults, validation and translation into dem::SceneSpec (the server checks submissions
# with it, the worker prepares runs with it).
add_library(pipeflow_scene
  scene_defaults.cpp
  scene_validation.cpp
  scene_preparation.cpp
  derived_values.cpp)
target_link_libraries(pipeflow_scene PUBLIC pipeflow_scene_file pipeflow_dem PRIVATE pipeflow_common)
