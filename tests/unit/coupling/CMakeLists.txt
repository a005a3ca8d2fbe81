# Coupling: drag and force kernels (no MPI), and the void fraction / momentum exchange on 2
# ranks (slab and METIS cuts, each compared with the same computation on one rank) and on 1.
tubebed_test(test_coupling_drag SOURCES test_drag.cpp DEPENDS coupling)
tubebed_test(test_coupling_voidfraction SOURCES test_voidfraction.cpp DEPENDS coupling RANKS 2)
set_tests_properties(test_coupling_voidfraction PROPERTIES TIMEOUT 300)
add_test(NAME test_coupling_voidfraction_np1
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 1 --oversubscribe
                 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_coupling_voidfraction>)
set_tests_properties(test_coupling_voidfraction_np1 PROPERTIES
                     LABELS mpi PROCESSORS 1 TIMEOUT 300
                     ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}"
                     WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
