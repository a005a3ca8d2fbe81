# Stability suite, series fluid_courant: water entering the empty 25.4 mm tube at 0.137 m/s
# (the paper's lower flow rate) on a small mesh, fluid only. Cells: 80 per layer, 3.75 mm
# tall, so the inlet Courant number U dt/dz is 36.5 dt (dt in s). The driver sets
# time.fluid_dt (a whole number of steps to time.end) and fluid.convection.
mesh:
  spec: {diameter: 0.0254, length: 0.15, core_cells: 4, radial_cells: 4, axial_layers: 40}
physics:
  particles: false
species:
  - {name: alumina, diameter: 0.006, density: 3690, youngs_modulus: 300.0e+9, poisson_ratio: 0.21}
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.137
time:
  end: 1.37               # s: ten steps at a Courant number of 5; the flow is still developing
  fluid_dt: 5.0e-3
output:
  fields_interval: 0.685
  monitor_interval: 0.137
