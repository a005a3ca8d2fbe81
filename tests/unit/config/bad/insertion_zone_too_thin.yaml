# expect: species[2].insert_z_max = 0.003 must exceed insert_z_min = 0.001 by at least the diameter 0.0048 (m)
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
    insert_z_min: 0.001
    insert_z_max: 0.003
time:
  end: 1.0
parallel:
  partitioner: slab
