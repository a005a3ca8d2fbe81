# The coupled CFD-DEM loop (src/app/coupled_run): a single sphere settling in still water
# (one-way and two-way coupling) and a small fluidized bed. They run under MPI: the fluid
# solver needs PETSc and a communicator.
tubebed_test(test_coupling_settling SOURCES test_settling.cpp DEPENDS app RANKS 1)
set_tests_properties(test_coupling_settling PROPERTIES TIMEOUT 120)
tubebed_test(test_coupling_fluidized SOURCES test_fluidized.cpp DEPENDS app RANKS 1)
set_tests_properties(test_coupling_fluidized PROPERTIES TIMEOUT 900)
tubebed_test(test_coupling_ergun SOURCES test_ergun.cpp DEPENDS app RANKS 1)
set_tests_properties(test_coupling_ergun PROPERTIES TIMEOUT 600)
tubebed_test(test_coupling_fluid_derivatives SOURCES test_fluid_derivatives.cpp DEPENDS app
             RANKS 1)
tubebed_test(test_coupling_voidfraction_rate SOURCES test_voidfraction_rate.cpp DEPENDS app
             RANKS 2)
