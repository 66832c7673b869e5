# The run file: H5MD 1.1 with pipeflow's layout on top.

# Reading a run file back: HDF5 only, no DEM code (the client's plots and the server's studies use it),
# and the XDMF beside it that ParaView opens (xdmf_writer.h).
add_library(pipeflow_run_file run_file.cpp xdmf_writer.cpp)
pipeflow_room_includes(pipeflow_run_file)
target_link_libraries(pipeflow_run_file PRIVATE pipeflow_common HDF5::HDF5)

# Writing it from observers on the core's time loop.
add_library(pipeflow_h5md h5md_writer.cpp checkpoint.cpp)
target_link_libraries(pipeflow_h5md PUBLIC pipeflow_scene pipeflow_run_file PRIVATE HDF5::HDF5)
