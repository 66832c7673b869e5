# The worker side: the DEM core, the parts that server and client share with the worker (text helpers,
# scenes, run files, the run summary), and the worker program. Each part is a room under worker/ whose headers are
# included by their room's name ("scene/scene_file.h").
add_subdirectory(dem)
add_subdirectory(common)
add_subdirectory(scene)
add_subdirectory(runfile)
add_subdirectory(summary)
add_subdirectory(src)
