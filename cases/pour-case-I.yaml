# Case I of the paper (150 alumina + 150 aluminum beads) poured into the tube without a fluid:
# the liquid is stood in for by buoyancy-reduced gravity and a linear drag (the coefficients of
# the peer LIGGGHTS runs: 5.97e-3 N s/m for alumina, 0.335 of it for aluminum, terminal
# velocities of about 0.5 m/s). Moduli are softened 100x so that a 5 us step resolves every
# contact (the step check prints the contact times); the settled heights barely depend on E.
# Species 2 is inserted low, species 1 above it, as in the paper's protocol.
name: pour-case-I
mesh:
  spec: ../mesh/tube-32k.yaml
physics:
  fluid: false
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 3.0e+9   # 300 GPa / 100
    poisson_ratio: 0.21
    restitution: 0.5
    friction: 0.5
    drag_coefficient: 5.97e-3
    count: 150
  - name: aluminum
    diameter: 0.0048
    density: 2760
    youngs_modulus: 7.1e+8   # 71 GPa / 100
    poisson_ratio: 0.34
    restitution: 0.5
    friction: 0.5
    drag_coefficient: 2.0e-3
    count: 150
dem:
  buoyancy_reduced_gravity: true
  stand_in_drag: true
time:
  end: 1.0
  dem_dt: 5.0e-6
output:
  monitor_interval: 0.01
