# expect: :15: species[2] must be a map of species keys, not the value 'aluminum'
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
  - aluminum
time:
  end: 1.0
parallel:
  partitioner: slab
