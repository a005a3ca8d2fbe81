# Parallel module on several ranks. One executable, run on 2 ranks (the main case), 1 rank
# (everything must also work without neighbours) and 4 ranks (a rank with two or more
# neighbours, as in the middle slabs and in METIS parts).
tubebed_test(test_parallel_mpi SOURCES test_parallel_mpi.cpp DEPENDS parallel particles RANKS 2)
set_tests_properties(test_parallel_mpi PROPERTIES TIMEOUT 300)

foreach(ranks 1 4)
  add_test(NAME test_parallel_mpi_np${ranks}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                   ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_parallel_mpi>)
  set_tests_properties(test_parallel_mpi_np${ranks} PROPERTIES
                       LABELS mpi PROCESSORS ${ranks} TIMEOUT 300
                       ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()

# The test main must report a failure that happened on another rank than 0.
add_test(NAME mpi_main_reports_failure_on_other_rank
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_parallel_mpi>
                 --gtest_color=no --gtest_also_run_disabled_tests
                 --gtest_filter=MpiMain.DISABLED_FailsOnLastRankOnly)
set_tests_properties(mpi_main_reports_failure_on_other_rank PROPERTIES
                     LABELS mpi PROCESSORS 2 TIMEOUT 120
                     ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
                     WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     PASS_REGULAR_EXPRESSION
                     "failed on rank\\(s\\) 1.*FAILED  \\] MpiMain.DISABLED_FailsOnLastRankOnly.*1 FAILED TEST")
