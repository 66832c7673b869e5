# The deploy scripts as a person runs them. deploy/credentials.sh, then a TLS server, a worker and the
# client on the command lines it prints (bash; fails without openssl, which deploy/install-deps.sh installs).
add_test(NAME deploy_credentials
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/credentials_test.sh
    $<TARGET_FILE:pipeflow-server> $<TARGET_FILE:pipeflow-worker> $<TARGET_FILE:pipeflow>)
set_tests_properties(deploy_credentials PROPERTIES LABELS service TIMEOUT 120)
