tubebed_test(test_parallel SOURCES test_partition.cpp DEPENDS parallel)
target_include_directories(test_parallel PRIVATE ${PROJECT_SOURCE_DIR}/tests/mpi)

# Layering: mpi.h only in src/parallel, hdf5 only in src/io, PETSc only in src/linsolve.
add_test(NAME layering
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
add_test(NAME layering_self_test
         COMMAND ${CMAKE_COMMAND} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/layering_scratch
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_self_test.cmake)
set_tests_properties(layering layering_self_test PROPERTIES LABELS unit)
