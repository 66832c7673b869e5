# Tests of the DEM core (links pipeflow_dem only): analytic cases of docs/physics.md §12 and hard cases.
pipeflow_test(test_dem_parameters SOURCES test_parameters.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_contact_laws SOURCES test_contact_laws.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_collisions SOURCES test_collisions.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_friction SOURCES test_friction.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_neighbors SOURCES test_neighbors.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_texture SOURCES test_texture.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_kernels SOURCES test_kernels.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_stability SOURCES test_stability.cpp LIBS pipeflow_dem)
pipeflow_test(test_dem_measurements SOURCES test_measurements.cpp LIBS pipeflow_dem)
# A team that waits for a thread that never comes hangs (Threads.ATeamGivenFewerThreadsRunsAsOneThread):
# each of these tests takes under 2 s.
pipeflow_test(test_dem_threads SOURCES test_threads.cpp LIBS pipeflow_dem OpenMP::OpenMP_CXX TIMEOUT 60)
