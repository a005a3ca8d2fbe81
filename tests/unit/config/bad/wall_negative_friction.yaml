# expect: :19: walls.bottom.friction = -0.1 is out of range: must be ≥ 0
name: bad
mesh:
  spec: ../../../../mesh/tube-4k.yaml
fluid:
  inlet_velocity: 0.137
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 300.0e+9
    poisson_ratio: 0.21
time:
  end: 1.0
walls:
  bottom:
    youngs_modulus: 63.0e+9
    poisson_ratio: 0.2
    friction: -0.1
