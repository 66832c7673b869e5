# The `flow` tier: short flows against references stored with their seed spread, tens of seconds of CPU
# each, part of deploy/test.sh; alone: `ctest -L flow`. flow_tier_reference regenerates the references.
pipeflow_test(test_flow_tier SOURCES test_flow_tier.cpp LIBS pipeflow_dem LABELS flow)
add_executable(flow_tier_reference flow_tier_reference.cpp)
target_link_libraries(flow_tier_reference PRIVATE pipeflow_dem)
target_include_directories(flow_tier_reference PRIVATE ${PROJECT_SOURCE_DIR}/tests)
