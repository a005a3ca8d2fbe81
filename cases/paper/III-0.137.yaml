# Case III of the paper (250 beads of species 1 over 150 of species 2) at Ū = 0.137 m/s.
base: base.yaml
fluid:
  inlet_velocity: 0.137
species:
  - count: 250
  - count: 150
