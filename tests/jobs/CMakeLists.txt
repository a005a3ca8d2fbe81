# The job tools: jobs/sweep.py (pytest, with the real tubebed for validation and a tiny local
# run). The shell job scripts are covered by the shellcheck test.
add_test(NAME jobs_sweep
         COMMAND ${TUBEBED_PYTHON} -m pytest -q -p no:cacheprovider
                 --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(jobs_sweep PROPERTIES
  LABELS "jobs" PROCESSORS 1 TIMEOUT 600 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  ENVIRONMENT "TUBEBED_BIN=$<TARGET_FILE:tubebed>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

# A real Slurm cluster of one node (slurm-wlm and munge, started in a scratch folder on ports
# of their own) runs a sweep's job array of two tiny cases; skipped (77) where it cannot start.
add_test(NAME jobs_slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:tubebed>
                 ${CMAKE_CURRENT_BINARY_DIR}/slurm ${TUBEBED_PYTHON})
set_tests_properties(jobs_slurm PROPERTIES
  LABELS "jobs;slurm" PROCESSORS 1 TIMEOUT 600 SKIP_RETURN_CODE 77
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} FAIL_REGULAR_EXPRESSION "FAIL:"
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
