# Whole-program tests of the tubebed and tubebed-mesh executables.
# A run passes when it exits with 0 and printed its pattern (expect_finished.sh), not on the
# pattern alone, which would let a crash after it through.
set(expect_finished bash ${CMAKE_CURRENT_SOURCE_DIR}/expect_finished.sh)
set(cli_script ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
add_test(NAME app_cli COMMAND bash ${cli_script} $<TARGET_FILE:tubebed> $<TARGET_FILE:tubebed-mesh>
                              ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(app_cli PROPERTIES LABELS "app" ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}")

# The self-test on 2 ranks, once per partitioner: every communication path checked.
foreach(partitioner slab metis)
  add_test(NAME app_smoke_2ranks_${partitioner}
           COMMAND ${expect_finished} "scatter-add verified"
                   ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                   $<TARGET_FILE:tubebed> selftest ${PROJECT_SOURCE_DIR}/tests/cases/smoke-4k.yaml
                   --set parallel.partitioner=${partitioner})
  set_tests_properties(app_smoke_2ranks_${partitioner} PROPERTIES
    LABELS "app;mpi" PROCESSORS 2 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
    FAIL_REGULAR_EXPRESSION "error")
endforeach()

# A DEM-only pour on 2 ranks, both partitioners: insertion, migration and ghosts in the time loop.
foreach(partitioner slab metis)
  add_test(NAME app_dem_pour_2ranks_${partitioner}
           COMMAND ${expect_finished} "100.0 %" ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                   $<TARGET_FILE:tubebed> run ${PROJECT_SOURCE_DIR}/tests/cases/pour-small.yaml
                   -o ${CMAKE_CURRENT_BINARY_DIR}/pour-${partitioner}
                   --set parallel.partitioner=${partitioner})
  set_tests_properties(app_dem_pour_2ranks_${partitioner} PROPERTIES
    LABELS "app;mpi" PROCESSORS 2 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
    FAIL_REGULAR_EXPRESSION "error")
endforeach()

# The output of a DEM-only run read back by postproc: pour-small on 2 ranks, then
# `postproc heights` and `postproc report` (no fields.h5: that section is skipped), then the
# snapshot count and sizes checked with h5py.
if(NOT TUBEBED_PYTHON)
  set(TUBEBED_PYTHON /usr/bin/python3 CACHE FILEPATH
      "Python with numpy, h5py, matplotlib and pytest for the postproc tests")
endif()
set(pour_output_dir ${CMAKE_CURRENT_BINARY_DIR}/pour-output)
set(postproc_env "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
add_test(NAME app_postproc_pour_run
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 $<TARGET_FILE:tubebed> run ${PROJECT_SOURCE_DIR}/tests/cases/pour-small.yaml
                 -o ${pour_output_dir})
set_tests_properties(app_postproc_pour_run PROPERTIES
  LABELS "postproc;app" PROCESSORS 2 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
  FIXTURES_SETUP pour_output FAIL_REGULAR_EXPRESSION "error")
foreach(subcommand heights report)
  add_test(NAME app_postproc_pour_${subcommand}
           COMMAND ${TUBEBED_PYTHON} -m postproc ${subcommand} ${pour_output_dir})
  set_tests_properties(app_postproc_pour_${subcommand} PROPERTIES
    LABELS "postproc;app" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} FIXTURES_REQUIRED pour_output
    ENVIRONMENT "${postproc_env}" FAIL_REGULAR_EXPRESSION "Traceback;: not done"
    RESOURCE_LOCK pour_output_post)
endforeach()
# 0.05 s at particles every 0.01 s: t = 0, 0.01, ..., 0.05 (6); monitor every 0.005 s: 11 rows.
add_test(NAME app_postproc_pour_snapshots
         COMMAND ${TUBEBED_PYTHON} ${PROJECT_SOURCE_DIR}/tests/postproc/check_dem_run.py
                 ${pour_output_dir} 6 80 11)
set_tests_properties(app_postproc_pour_snapshots PROPERTIES
  LABELS "postproc;app" FIXTURES_REQUIRED pour_output ENVIRONMENT "${postproc_env}")

# The demo (cases/demo.yaml): a short coupled layer inversion on 2 ranks, checked for the
# inversion and the bed's pressure drop, then post-processed.
set(demo_output_dir ${CMAKE_CURRENT_BINARY_DIR}/demo-run)
add_test(NAME app_demo_inversion_run
         COMMAND ${expect_finished} "100.0 %" ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 $<TARGET_FILE:tubebed> run ${PROJECT_SOURCE_DIR}/cases/demo.yaml
                 -o ${demo_output_dir})
set_tests_properties(app_demo_inversion_run PROPERTIES
  LABELS "app;mpi;coupling" PROCESSORS 2 TIMEOUT 900 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
  FIXTURES_SETUP demo_output FAIL_REGULAR_EXPRESSION "error")
add_test(NAME app_demo_inversion_check
         COMMAND ${TUBEBED_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_demo.py ${demo_output_dir})
set_tests_properties(app_demo_inversion_check PROPERTIES
  LABELS "app;coupling" FIXTURES_REQUIRED demo_output ENVIRONMENT "${postproc_env}")
add_test(NAME app_demo_report
         COMMAND ${TUBEBED_PYTHON} -m postproc report ${demo_output_dir})
set_tests_properties(app_demo_report PROPERTIES
  LABELS "postproc;app" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} FIXTURES_REQUIRED demo_output
  ENVIRONMENT "${postproc_env}" FAIL_REGULAR_EXPRESSION "Traceback;: not done")

# Partition independence of the coupled loop: case I's bed on 1 rank, 2 slab and 2 METIS ranks.
set(partition_dirs "")
# `balanced`: 2 slab ranks with the measured load balance, forced to move its cuts at the first
# check (step 25) and to judge them 20 steps later: a rebuild mid-run must not change the run
# beyond the solver tolerance either.
# `demslabs`: 2 slab ranks whose DEM sub-steps run on slabs of their own, cut by particle count
# (parallel.dem_partition: particles): the particles migrate there and back every fluid step.
foreach(layout np1 slab metis balanced demslabs)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/partition-${layout})
  list(APPEND partition_dirs ${dir})
  set(extra "")
  if(layout STREQUAL np1)
    set(ranks 1)
    set(partitioner slab)
  elseif(layout STREQUAL balanced)
    set(ranks 2)
    set(partitioner slab)
    set(extra --set parallel.balance=measured --set parallel.rebalance_threshold=1.0001
              --set parallel.rebalance_interval=0.01)
  elseif(layout STREQUAL demslabs)
    set(ranks 2)
    set(partitioner slab)
    set(extra --set parallel.dem_partition=particles)
  else()
    set(ranks 2)
    set(partitioner ${layout})
  endif()
  add_test(NAME app_coupled_partition_run_${layout}
           COMMAND ${expect_finished} "100.0 %"
                   ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                   $<TARGET_FILE:tubebed> run ${PROJECT_SOURCE_DIR}/tests/cases/partition-case-I.yaml
                   -o ${dir} --set parallel.partitioner=${partitioner} ${extra})
  set_tests_properties(app_coupled_partition_run_${layout} PROPERTIES
    LABELS "app;mpi;coupling" PROCESSORS ${ranks} TIMEOUT 900 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
    FIXTURES_SETUP coupled_partition FAIL_REGULAR_EXPRESSION "error")
endforeach()
add_test(NAME app_coupled_partition_check
         COMMAND ${TUBEBED_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_partition.py ${partition_dirs})
set_tests_properties(app_coupled_partition_check PROPERTIES
  LABELS "app;coupling" FIXTURES_REQUIRED coupled_partition ENVIRONMENT "${postproc_env}")

# Checkpoint and restart of a coupled run: bitwise on the same rank count, across rank counts,
# SIGTERM and SIGKILL (restart_test.sh says what each checks).
add_test(NAME app_coupled_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh $<TARGET_FILE:tubebed>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/restart ${TUBEBED_PYTHON})
set_tests_properties(app_coupled_restart PROPERTIES
  LABELS "app;mpi;restart" PROCESSORS 2 TIMEOUT 900 ENVIRONMENT "${postproc_env}"
  FAIL_REGULAR_EXPRESSION "FAIL:")

# Checkpoint and restart of DEM-only and fluid-only runs: bitwise from the halfway checkpoint,
# clean stops on SIGUSR1 and SIGTERM, kinds of run kept apart (the script says what each checks).
add_test(NAME app_single_physics_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/restart_single_physics_test.sh
                 $<TARGET_FILE:tubebed> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/restart-single ${TUBEBED_PYTHON})
set_tests_properties(app_single_physics_restart PROPERTIES
  LABELS "app;mpi;restart" PROCESSORS 2 TIMEOUT 600 ENVIRONMENT "${postproc_env}"
  FAIL_REGULAR_EXPRESSION "FAIL:")

# time.dem_dt: auto and dem.stiffness_scale, resolved before a run (no MPI needed).
tubebed_test(test_app_dem_step SOURCES test_dem_step.cpp DEPENDS app)

# A fault found by one rank of a coupled run: the first landing trips an overlap guard of 1e-4 r
# on the lower slab's rank only. That rank reports it, naming the stage and both clocks, and
# the run ends (a rank that unwound into the output files' collective close would wait for the
# other forever; the timeout catches that).
add_test(NAME app_fault_one_rank_of_2
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 $<TARGET_FILE:tubebed> run ${PROJECT_SOURCE_DIR}/tests/cases/restart-small.yaml
                 -o ${CMAKE_CURRENT_BINARY_DIR}/fault-2ranks --set dem.overlap_guard_fraction=1e-4)
set_tests_properties(app_fault_one_rank_of_2 PROPERTIES
  LABELS "app;mpi" PROCESSORS 2 TIMEOUT 300 ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
  PASS_REGULAR_EXPRESSION
  "error \\[rank 0\\]: settling stage, fluid step from t = [0-9.]+ s: DEM stopped at DEM time [0-9.]+ s \\(from the insertion\\): overlap beyond")
