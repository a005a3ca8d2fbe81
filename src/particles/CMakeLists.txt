tubebed_module(particles SOURCES store.cpp DEPENDS core)
