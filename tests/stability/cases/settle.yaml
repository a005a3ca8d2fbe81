# Stability suite, series coupling: one 0.2 mm bead (D/d = 127) released at rest 90 mm up a
# 0.1 m tube of still water and settling at its terminal velocity (Re 0.4–17 over the
# density ratios). The driver sets the bead's density, time.fluid_dt (against its response
# time), time.end, time.dem_dt, coupling.two_way and the drag and virtual-mass treatments.
# The bead never touches a wall before the end, so the DEM step need not resolve a contact.
mesh:
  spec: {diameter: 0.0254, length: 0.1, core_cells: 3, radial_cells: 3, axial_layers: 25}
species:
  - name: bead
    diameter: 0.0002
    density: 2000
    youngs_modulus: 300.0e+6
    poisson_ratio: 0.21
    count: 1
    insert_z_min: 0.0899
    insert_z_max: 0.0901
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0
dem:
  max_impact_speed: 0.1
  accept_long_time_step: true   # no contact happens; the step is set by the fluid step
time:
  end: 0.2
  fluid_dt: 1.0e-3
  dem_dt: 1.0e-4
coupling:
  drag: gidaspow
  virtual_mass: false
output:
  particles_interval: 0.01
  fields_interval: 0.1
  monitor_interval: 0.01
