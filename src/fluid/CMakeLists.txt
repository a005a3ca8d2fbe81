tubebed_module(fluid SOURCES settings.cpp fluid_solver.cpp momentum.cpp DEPENDS fields linsolve)
