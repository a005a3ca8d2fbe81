# The job tools: jobs/sweep.py (pytest, with the real tubebed for validation and a tiny local
# run). The shell job scripts are covered by the shellcheck test.
add_test(NAME jobs_sweep
         COMMAND ${TUBEBED_PYTHON} -m pytest -q -p no:cacheprovider
                 --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(jobs_sweep PROPERTIES
  LABELS "jobs" PROCESSORS 1 TIMEOUT 600 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  ENVIRONMENT "TUBEBED_BIN=$<TARGET_FILE:tubebed>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
