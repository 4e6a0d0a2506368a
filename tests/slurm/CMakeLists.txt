# docs/cluster.md's Slurm scripts on a single-node cluster that
# scripts/slurm-local.sh starts and stops around each case (root, Debian's
# slurm-wlm and munge; skipped otherwise): slurm_runs.sh says what;
# slurm_local.sh tests slurm-local.sh itself (exit status, processes left
# behind, a daemon that does not come up, missing packages).
foreach(case tune seeds resume)
  add_test(NAME SlurmRuns.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_runs.sh $<TARGET_FILE:petune>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/runs ${case})
endforeach()
add_test(NAME SlurmLocal.lifecycle
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_local.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/runs)
# 3 ranks per job on the 2 cores, and one cluster at a time: not beside
# other tests. 77: Slurm or munge missing, or not root. The scripts bound
# every wait themselves, well inside ctest's timeout: a timeout's SIGKILL
# would leave the cluster's daemons running (the next slurm-local.sh stops
# them).
set_tests_properties(SlurmRuns.tune SlurmRuns.seeds SlurmRuns.resume SlurmLocal.lifecycle
                     PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS slurm SKIP_RETURN_CODE 77)
