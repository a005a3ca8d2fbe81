tubebed_test(test_core SOURCES test_timer.cpp DEPENDS core)
