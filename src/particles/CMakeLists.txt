tubebed_module(particles SOURCES store.cpp neighbours.cpp insertion.cpp DEPENDS core)
