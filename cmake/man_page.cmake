# cmake -DPROGRAM=path -DNAME=name -DHELP2MAN=path -DGZIP=path -DPAGES=dir -P man_page.cmake
# Writes DIR/NAME.1.gz and DIR/NAME-SUBCOMMAND.1.gz for each subcommand in NAME's --help (after
# "Subcommands:"), with help2man. help2man runs a command by its path and names the page after it, so
# each page gets a bash wrapper named after it that runs the program under NAME (exec -a), for a usage
# line "pipeflow submit ..." rather than the build tree's path.
execute_process(COMMAND ${PROGRAM} --help OUTPUT_VARIABLE help RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} --help failed (${status})")
endif()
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
  execute_process(COMMAND ${PAGES}.wrappers/${page} --help OUTPUT_VARIABLE page_help)
  string(REGEX REPLACE "\n.*" "" description "${page_help}")
  string(REGEX REPLACE "^${NAME}: " "" description "${description}")
  string(REGEX REPLACE "\\. [A-Z].*" "" description "${description}")

  # help2man names the page after the first word of --version, which for a subcommand is the program's.
  execute_process(COMMAND ${PAGES}.wrappers/${page} --version OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE)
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

  execute_process(COMMAND ${HELP2MAN} --no-info "--name=${description}" "--version-string=${version}"
                          "--source=${release}"
                          --include=${PAGES}.wrappers/${page}.h2m
                          --output=${PAGES}/${page}.1 ${PAGES}.wrappers/${page}
                  RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "help2man failed on ${page} (${status})")
  endif()
  execute_process(COMMAND ${GZIP} -9 -n -f ${PAGES}/${page}.1 RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "gzip failed on ${page}.1 (${status})")
  endif()
endforeach()
