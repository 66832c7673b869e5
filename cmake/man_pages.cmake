# Man pages made from the programs' own --help and --version by help2man at build time: one page per
# program and one per subcommand (pipeflow-submit(1), pipeflow-worker-run(1)), found in the program's
# --help, so that a new subcommand gets its page without a change here. Installed to share/man/man1/.
find_program(PIPEFLOW_HELP2MAN help2man)
find_program(PIPEFLOW_GZIP gzip)
if(NOT PIPEFLOW_HELP2MAN OR NOT PIPEFLOW_GZIP)
  message(FATAL_ERROR "The man pages need help2man and gzip (deploy/install-deps.sh installs them); "
                      "-DPIPEFLOW_MAN_PAGES=OFF builds without them")
endif()

set(stamps)
foreach(program pipeflow pipeflow-server pipeflow-worker)
  set(pages ${PROJECT_BINARY_DIR}/man/${program})
  add_custom_command(
    OUTPUT ${pages}.stamp
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> -DNAME=${program}
            -DHELP2MAN=${PIPEFLOW_HELP2MAN} -DGZIP=${PIPEFLOW_GZIP} -DPAGES=${pages}
            -P ${CMAKE_CURRENT_LIST_DIR}/man_page.cmake
    COMMAND ${CMAKE_COMMAND} -E touch ${pages}.stamp
    DEPENDS ${program} ${CMAKE_CURRENT_LIST_DIR}/man_page.cmake
    COMMENT "Writing the man pages of ${program}"
    VERBATIM)
  list(APPEND stamps ${pages}.stamp)
  install(DIRECTORY ${pages}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT programs)
endforeach()
add_custom_target(pipeflow_man_pages ALL DEPENDS ${stamps})
