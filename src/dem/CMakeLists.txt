tubebed_module(dem
  SOURCES settings.cpp contact/kinematics.cpp contact_registry.cpp timestep.cpp dem_system.cpp
          bed_metrics.cpp
  DEPENDS particles core)
