# Stability suite, series dem_step: one alumina bead (the paper's species 1) dropped onto the
# bottom wall from 50.97 mm above contact, so that it strikes at 1.00 m/s (the step check's
# dem.max_impact_speed), in a DEM-only scene. The driver sets time.dem_dt as a fraction of the
# bead–bottom wall Hertz contact time, and species[1].youngs_modulus for the softened runs.
# The bead is placed at rest with its centre at 0.05397 m (the zone is one diameter and 10 µm tall);
# it strikes at t = 0.102 s and its rebound peaks near 0.153 s.
mesh:
  spec: {diameter: 0.0254, length: 0.1, core_cells: 2, radial_cells: 2, axial_layers: 10}
physics:
  fluid: false
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 300.0e+9
    poisson_ratio: 0.21
    restitution: 0.5
    friction: 0.5
    count: 1
    insert_z_min: 0.05097
    insert_z_max: 0.05698
dem:
  max_impact_speed: 1.0
  accept_long_time_step: true   # the series goes past the step check's limit on purpose
time:
  end: 0.16
  dem_dt: 1.0e-6
output:
  particles_interval: 1.0e-3    # s: several snapshots in free flight either side of the impact
  monitor_interval: 1.0e-3
