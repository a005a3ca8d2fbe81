# Validation 4: a void-fraction wave ε = 1 − 0.5 exp(−((z − 0.06 − c t)/0.015)²) travelling up
# the tube at c = 0.02 m/s, Ū = 0.05 m/s, slip wall. Documentation of test_fluid_epswave
# (ctest -R epswave): with the pressure solved to 1e-12, the discrete continuity
# Σ V ∂ε/∂t + Σ F over the cells stays ≤ 1e-10 of the through-flow (measured 2e-16; largest
# single cell 9e-18), and u_z matches the exact 1-D solution u = c + (Ū − c)/ε within 0.5 %
# (measured 0.24 %) after 100 steps.
name: epswave
mesh:
  diameter: 0.0254
  length: 0.15
  core_cells: 4
  radial_cells: 4
  axial_layers: 100
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.05
  slip_wall: true
  pressure: {absolute_tolerance: 1.0e-14, relative_tolerance: 1.0e-12, final_relative_tolerance: 1.0e-12}
  momentum: {absolute_tolerance: 1.0e-12}
time:
  end: 0.5
  fluid_dt: 5.0e-3
