# Stability suite, series void_fraction: 40 aluminum beads of 4.8 mm (the paper's species 2,
# moduli softened 1000 times) fall through water flowing up at 0.137 m/s, in a 60 mm tube
# whose mesh the driver sets (cell size against the bead diameter) with coupling.void_fraction.
# The buoyant weight of the bed per tube section is 78.9 Pa.
mesh:
  spec: {diameter: 0.0254, length: 0.06, core_cells: 4, radial_cells: 3, axial_layers: 15}
species:
  - name: aluminum
    diameter: 0.0048
    density: 2760
    youngs_modulus: 71.0e+6
    poisson_ratio: 0.34
    restitution: 0.5
    friction: 0.5
    count: 40
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.137
time:
  end: 0.3
  fluid_dt: 5.0e-4
  dem_dt: 1.25e-5         # s, 0.054 of the bead–bead Hertz contact time at 1 m/s
coupling:
  drag: gidaspow
  inlet_ramp_time: 0.05
  bandwidth: 2            # diameters: the map of STABILITY.md was measured at the former default
output:
  particles_interval: 0.02
  fields_interval: 0.05
  monitor_interval: 0.005
