# Output writers: text and formulas on one process; the parallel HDF5 writers and the XDMF
# sidecars on 2 ranks; the files of a run killed with SIGKILL (crash tests have "restart" in
# their names).
tubebed_test(test_io SOURCES test_io.cpp DEPENDS io)
tubebed_test(test_io_mpi SOURCES test_io_mpi.cpp DEPENDS io RANKS 2)
set_tests_properties(test_io_mpi PROPERTIES TIMEOUT 300)

add_executable(io_crash_tool io_crash_tool.cpp)
target_link_libraries(io_crash_tool PRIVATE tubebed_warnings tubebed::io)
foreach(mode between during batched)
  add_test(NAME io_restart_killed_run_readable_${mode}
           COMMAND ${CMAKE_COMMAND} -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DTOOL=$<TARGET_FILE:io_crash_tool>
                   -DFOLDER=${PROJECT_BINARY_DIR}/test-output/io/killed-${mode} -DMODE=${mode}
                   -DRANKS=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_crash_test.cmake)
  set_tests_properties(io_restart_killed_run_readable_${mode} PROPERTIES
                       LABELS "mpi;restart" PROCESSORS 2 TIMEOUT 300
                       ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}")
endforeach()

# Prints z_top and z_int of "z radius species" lines from stdin: the check that postproc's
# Python gives the same numbers (tests/postproc).
add_executable(io_bed_heights_tool bed_heights_tool.cpp)
target_link_libraries(io_bed_heights_tool PRIVATE tubebed_warnings tubebed::io)

# The ParaView test (tests/postproc, label paraview) opens the sidecars test_io_mpi writes.
set_tests_properties(test_io_mpi PROPERTIES FIXTURES_SETUP io_xdmf_files)

# Not a test: measures the output cost at the reference sizes (docs/output.md, "Cost").
add_executable(io_output_benchmark io_output_benchmark.cpp)
target_link_libraries(io_output_benchmark PRIVATE tubebed_warnings tubebed::io)
