# cmake -DPROGRAM=path -DNAME=name -DHELP2MAN=path -DGZIP=path -DPAGES=dir -P man_page.cmake
# Writes PAGES/NAME.1.gz and PAGES/NAME-SUBCOMMAND.1.gz for each subcommand in NAME's --help (after
# "Subcommands:"), with help2man. help2man runs a command by its path and names the page after it, so
# each page gets a bash wrapper named after it that runs the program under NAME (exec -a), for a usage
# line "pipeflow submit ..." rather than the build tree's path.

# run(VARIABLE COMMAND...): the command's standard output into VARIABLE; stops the build when it fails.
function(run variable)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE output RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${command} failed (${status})")
  endif()
  set(${variable} "${output}" PARENT_SCOPE)
endfunction()

run(help ${PROGRAM} --help)
set(subcommands)
if(help MATCHES "\nSubcommands:\n(.*)")
  string(REGEX REPLACE "\n\n.*" "" listed "\n${CMAKE_MATCH_1}")
  string(REGEX MATCHALL "\n  [a-z][a-z0-9-]*" subcommands "${listed}")
  list(TRANSFORM subcommands STRIP)
endif()

file(REMOVE_RECURSE ${PAGES} ${PAGES}.wrappers)
file(MAKE_DIRECTORY ${PAGES} ${PAGES}.wrappers)
set(all_pages ${NAME})
foreach(subcommand ${subcommands})
  list(APPEND all_pages ${NAME}-${subcommand})
endforeach()
foreach(page ${all_pages})
  string(REGEX REPLACE "^${NAME}-?" "" subcommand ${page})
  file(WRITE ${PAGES}.wrappers/${page} "#!/bin/bash\nexec -a ${NAME} ${PROGRAM} ${subcommand} \"$@\"\n")
  file(CHMOD ${PAGES}.wrappers/${page} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)

  # The page's one-line NAME: the first line of its --help without the program's name, to its first sentence.
  run(page_help ${PAGES}.wrappers/${page} --help)
  string(REGEX REPLACE "\n.*" "" description "${page_help}")
  string(REGEX REPLACE "^${NAME}: " "" description "${description}")
  string(REGEX REPLACE "\\. [A-Z].*" "" description "${description}")

  # help2man names the page after the first word of --version, which for a subcommand is the program's.
  run(version ${PAGES}.wrappers/${page} --version)
  string(STRIP "${version}" version)
  string(REGEX REPLACE "^${NAME} " "${page} " version "${version}")
  # The footer names the release, not the code identity, which is too long for it.
  string(REGEX REPLACE "^[^ ]+ ([^ ]+).*" "pipeflow \\1" release "${version}")

  set(see_also)
  if(subcommand)
    set(see_also "${NAME}(1)")
  else()
    foreach(other pipeflow pipeflow-server pipeflow-worker)
      if(NOT other STREQUAL NAME)
        list(APPEND see_also "${other}(1)")
      endif()
    endforeach()
    foreach(other ${subcommands})
      list(APPEND see_also "${NAME}-${other}(1)")
    endforeach()
  endif()
  list(JOIN see_also ", " see_also)
  file(WRITE ${PAGES}.wrappers/${page}.h2m "[SEE ALSO]\n${see_also}\n.PP\nThe README of the pipeflow sources.\n")

  # Not through run(): the description may hold a semicolon, which a function's arguments would split at.
  execute_process(COMMAND ${HELP2MAN} --no-info "--name=${description}" "--version-string=${version}"
                          "--source=${release}"
                          --include=${PAGES}.wrappers/${page}.h2m
                          --output=${PAGES}/${page}.1 ${PAGES}.wrappers/${page}
                  RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "help2man failed on ${page} (${status})")
  endif()
  run(unused ${GZIP} -9 -n -f ${PAGES}/${page}.1)
endforeach()
