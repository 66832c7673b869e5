# The worker side: the DEM core, the parts that server and client share with the worker (text helpers, the log,
# scenes, run files, the run summary, the code identity), and the worker program. Each part is a room
# under worker/ whose headers are included by their room's name ("scene/scene_file.h").

# pipeflow_room_includes(TARGET): TARGET exports an include root that holds its own room alone (a link
# named after the room's folder, in the build tree), so that "room/header.h" resolves for the target and
# those that link it, and a header of a room they do not link does not compile.
function(pipeflow_room_includes target)
  get_filename_component(room ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(root ${CMAKE_CURRENT_BINARY_DIR}/include)
  if(NOT EXISTS ${root}/${room})
    file(MAKE_DIRECTORY ${root})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${root}/${room} SYMBOLIC)
  endif()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>)
endfunction()

add_subdirectory(dem)
if(NOT PIPEFLOW_SERVICE)
  return()  # the core alone (PIPEFLOW_SERVICE=OFF): the other rooms are parts of the programs
endif()
add_subdirectory(common)
add_subdirectory(logging)
add_subdirectory(scene)
add_subdirectory(runfile)
add_subdirectory(summary)
add_subdirectory(identity)
add_subdirectory(src)
