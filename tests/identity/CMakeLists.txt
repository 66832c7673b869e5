# The code identity's script (worker/identity/code_identity.cmake) over a scratch tree: which changes
# give a new identity and which do not.
add_test(NAME code_identity_test
         COMMAND ${CMAKE_COMMAND} -DIDENTITY_SCRIPT=${PROJECT_SOURCE_DIR}/worker/identity/code_identity.cmake
                 -DREPOSITORY=${PROJECT_SOURCE_DIR} -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/code_identity_test.cmake)
