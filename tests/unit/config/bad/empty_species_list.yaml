# expect: :9: species must be a non-empty list of species (- name: ...), not an empty list
name: bad
mesh:
  spec: ../../../../mesh/tube-4k.yaml
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.137
species: []
time:
  end: 1.0
parallel:
  partitioner: slab
