# Whole-program tests of the tubebed and tubebed-mesh executables.
set(cli_script ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
add_test(NAME app_cli COMMAND bash ${cli_script} $<TARGET_FILE:tubebed> $<TARGET_FILE:tubebed-mesh>
                              ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(app_cli PROPERTIES LABELS "app" ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}")

# The smoke run on 2 ranks, once per partitioner: every communication path checked in the run.
foreach(partitioner slab metis)
  add_test(NAME app_smoke_2ranks_${partitioner}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                   $<TARGET_FILE:tubebed> run ${PROJECT_SOURCE_DIR}/tests/cases/smoke-4k.yaml
                   -o ${CMAKE_CURRENT_BINARY_DIR}/smoke-${partitioner}
                   --set parallel.partitioner=${partitioner})
  set_tests_properties(app_smoke_2ranks_${partitioner} PROPERTIES
    LABELS "app;mpi" PROCESSORS 2 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "scatter-add verified" FAIL_REGULAR_EXPRESSION "error")
endforeach()
