# Validation 1: developed laminar pipe flow at Re_D = 100 against Hagen–Poiseuille.
# Documentation of the case that the ctest test_fluid_poiseuille runs (ctest -R poiseuille);
# `tubebed run` does not drive the fluid yet. SI units. The fluid keys are the proposed
# case-file names of fluid::FluidSettings (src/fluid/settings.hpp).
#
# Three O-grids of 4·c wall faces, c = 4, 6, 8 (80, 180, 320 cells per layer), 10 layers over
# 0.1 m. Each mesh is built with the diameter that gives its wall polygon the area of the
# 25.4 mm circle, so that the flow rate Ū·πR² is the circle's. The inlet carries the
# developed profile and the run starts from it, so the middle layer is developed.
# Checks: profile L2 error ≤ 1 % on the finest mesh, −dp/dz within 1 % of 32 μŪ/D², the error
# falls at order ≥ 1.8 from c = 4 to 8. Measured: 1.61 %, 0.72 %, 0.41 %; dp/dz ratio 1.0189,
# 1.0077, 1.0037; order 1.97.
name: poiseuille
mesh:
  diameter: 0.0254       # circle; the mesh diameter is scaled per mesh (see above)
  length: 0.1
  core_cells: 8          # also 4 and 6
  radial_cells: 8
  axial_layers: 10
fluid:
  density: 1000
  viscosity: 0.1         # Pa·s: ν = 1e-4 m²/s, so the profile settles in a few seconds
  inlet_velocity: 0.3937 # m/s: Re_D = Ū D / ν = 100
  inlet_profile: parabolic
  convection: limited_linear
  slip_wall: false
  pressure: {absolute_tolerance: 1.0e-10, relative_tolerance: 0, final_relative_tolerance: 0}
  momentum: {absolute_tolerance: 1.0e-10}
time:
  fluid_dt: 0.01         # s; 150 steps
