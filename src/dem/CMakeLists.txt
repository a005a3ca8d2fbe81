tubebed_module(dem
  SOURCES settings.cpp contact/kinematics.cpp contact/hertz_mindlin_block.cpp contact_registry.cpp
          timestep.cpp dem_system.cpp integration.cpp bed_metrics.cpp
  DEPENDS particles core)
# The block kernel vectorizes only without errno from sqrt and, below AVX-512 (whose masks
# need no speculation), only if its selects may evaluate both sides (-fno-trapping-math: no FP
# exception is looked at; the values are the same). It must not fuse multiply-adds (it matches
# the scalar kernel bit for bit): contact/hertz_mindlin_block.hpp.
set_source_files_properties(contact/hertz_mindlin_block.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
set_source_files_properties(integration.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
