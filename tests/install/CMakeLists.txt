# `cmake --install` into a prefix in the build tree (once, fixture pipeflow_installed), then what a user
# of the installed tree does: a project of its own built against find_package(pipeflow), and, with the
# man pages, the programs' --version and man pages. They read the built tree, so they run after a full
# build (deploy/test.sh).
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
add_test(NAME install_tree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_tree_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${prefix} ${PIPEFLOW_SERVICE} ${PIPEFLOW_MAN_PAGES})
set_tests_properties(install_tree PROPERTIES LABELS install FIXTURES_SETUP pipeflow_installed TIMEOUT 120)

# The consumer links the core as built here: with the sanitizers when they are on.
set(consumer_link_flags "")
if(PIPEFLOW_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${CMAKE_COMMAND} ${prefix}
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer ${CMAKE_CXX_COMPILER} ${PROJECT_VERSION} "${consumer_link_flags}")
set_tests_properties(install_consumer PROPERTIES LABELS install FIXTURES_REQUIRED pipeflow_installed TIMEOUT 300)

if(PIPEFLOW_MAN_PAGES)
  add_test(NAME install_programs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs_test.sh ${prefix} ${PROJECT_VERSION})
  set_tests_properties(install_programs PROPERTIES LABELS install FIXTURES_REQUIRED pipeflow_installed TIMEOUT 120)
endif()

# The .deb packages (README "Install"): cpack, their fields and contents, the unpacked tree in use.
if(PIPEFLOW_MAN_PAGES)
  add_test(NAME install_deb
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_CPACK_COMMAND} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/deb ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${CMAKE_COMMAND}
                   ${CMAKE_CXX_COMPILER} ${PROJECT_VERSION} "${consumer_link_flags}")
  set_tests_properties(install_deb PROPERTIES LABELS install TIMEOUT 600)
endif()
