# Fluid solver validations (ctest -R poiseuille|entrance|porous|epswave|partition). They run
# under MPI: the solver needs PETSc and a communicator.
tubebed_test(test_fluid_poiseuille SOURCES test_fluid_poiseuille.cpp DEPENDS fluid mesh RANKS 1)
tubebed_test(test_fluid_porous SOURCES test_fluid_porous.cpp DEPENDS fluid mesh RANKS 1)
tubebed_test(test_fluid_epswave SOURCES test_fluid_epswave.cpp DEPENDS fluid mesh RANKS 1)
tubebed_test(test_fluid_convection SOURCES test_fluid_convection.cpp DEPENDS fluid mesh RANKS 1)
tubebed_test(test_fluid_partition SOURCES test_fluid_partition.cpp DEPENDS fluid mesh RANKS 2)

# The benchmark and comparison driver (jobs/bench/fluid.sh); not a test.
add_executable(tubebed-bench-fluid bench_fluid.cpp)
target_link_libraries(tubebed-bench-fluid PRIVATE tubebed_warnings tubebed::fluid tubebed::mesh)
tubebed_test(test_fluid_entrance SOURCES test_fluid_entrance.cpp DEPENDS fluid mesh RANKS 1)
tubebed_test(test_fluid_faults SOURCES test_fluid_faults.cpp DEPENDS fluid mesh RANKS 2)
tubebed_test(test_linsolve_fields SOURCES test_linsolve_fields.cpp DEPENDS fluid mesh RANKS 2)
tubebed_test(test_fluid_extruded SOURCES test_fluid_extruded.cpp DEPENDS fluid mesh RANKS 2)
