# Tests of scenes: files, --set overrides, defaults and validation.
pipeflow_test(scene_test
  SOURCES scene_file_test.cpp scene_validation_test.cpp
  LIBS pipeflow_scene pipeflow_common)
