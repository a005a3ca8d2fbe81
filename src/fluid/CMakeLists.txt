tubebed_module(fluid
  SOURCES settings.cpp fluid_solver.cpp momentum.cpp extruded_preconditioner.cpp
  DEPENDS fields linsolve
  LIBS tubebed_cblas)
