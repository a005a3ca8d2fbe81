# expect: :24: dem.stiffness_scale = 0 is out of range: must be in (0, 1]
name: bad
mesh:
  spec: ../../../../mesh/tube-4k.yaml
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.137
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 300.0e+9
    poisson_ratio: 0.21
  - name: aluminum
    diameter: 0.0048
    density: 2760
    youngs_modulus: 71.0e+9
    poisson_ratio: 0.34
time:
  end: 1.0
  dem_dt: 1.0e-6
dem:
  stiffness_scale: 0
parallel:
  partitioner: slab
