# The worker side: the DEM core and the program that runs it.
add_subdirectory(dem)
add_subdirectory(src)
