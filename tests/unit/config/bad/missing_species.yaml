# expect: missing required key 'species'
name: bad
mesh:
  spec: ../../../../mesh/tube-4k.yaml
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.137
time:
  end: 1.0
parallel:
  partitioner: slab
