tubebed_module(config SOURCES case.cpp schema.cpp DEPENDS core LIBS yaml-cpp)
