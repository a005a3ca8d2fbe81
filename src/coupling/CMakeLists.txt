tubebed_module(coupling
  SOURCES cells.cpp sphere_quadrature.cpp diffusion_smoother.cpp void_fraction.cpp
          void_fraction_registry.cpp drag_registry.cpp forces.cpp exchange.cpp
  DEPENDS core mesh particles parallel
  LIBS tubebed_cblas)
