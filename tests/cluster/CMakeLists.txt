# The Snakemake workflow on a one-node Slurm cluster the test starts and stops itself
# (docs/workflow.md). Needs root and the packages of `make deps`; exit 77 = skipped.
add_test(NAME slurm_workflow
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(slurm_workflow PROPERTIES
  LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 900 PROCESSORS 2 COST 200)
