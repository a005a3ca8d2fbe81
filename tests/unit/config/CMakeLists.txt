tubebed_test(test_config SOURCES test_case.cpp test_schema.cpp DEPENDS config)
