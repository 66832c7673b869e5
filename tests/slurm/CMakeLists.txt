# Workers as a Slurm job array (deploy/slurm/) against a real server, in a private single-node Slurm,
# one of them preempted mid-job (bash). Skipped, exit 77, where slurm-wlm and munge are not installed or
# not as root.
add_test(NAME slurm_preemption
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh
    $<TARGET_FILE:pipeflow-server> $<TARGET_FILE:pipeflow-worker> $<TARGET_FILE:pipeflow>)
# Two Slurm tasks and a local run share the cores with the tests beside it.
set_tests_properties(slurm_preemption PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300 PROCESSORS 2)
