# Flow-level validation against the paper (docs/physics.md §10, §12.5): minutes per case, so labelled
# `long` and left out of the default test run: `ctest -L long`.
pipeflow_test(test_flow_validation SOURCES test_flow_validation.cpp LIBS pipeflow_dem pipeflow_fits LABELS long)
