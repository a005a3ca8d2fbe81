tubebed_test(test_particles SOURCES test_store.cpp DEPENDS particles)
