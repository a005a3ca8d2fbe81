tubebed_test(test_particles SOURCES test_store.cpp DEPENDS particles)
tubebed_test(test_particles_insertion SOURCES test_insertion.cpp DEPENDS particles core)
