# A small DEM-only pour (no fluid): 40 + 40 beads with moduli softened 100x, falling under
# buoyancy-reduced gravity with the stand-in drag, on the 4 000-cell test tube's partition.
name: pour-small
mesh:
  spec: ../../mesh/tube-4k.yaml
physics:
  fluid: false
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 3.0e+9
    poisson_ratio: 0.21
    drag_coefficient: 5.97e-3
    count: 40
  - name: aluminum
    diameter: 0.0048
    density: 2760
    youngs_modulus: 7.1e+8
    poisson_ratio: 0.34
    drag_coefficient: 2.0e-3
    count: 40
dem:
  buoyancy_reduced_gravity: true
  stand_in_drag: true
time:
  end: 0.05
  dem_dt: 5.0e-6
output:
  monitor_interval: 0.005
