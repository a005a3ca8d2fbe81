# Case I of the paper (150 beads of species 1 over 150 of species 2) at Ū = 0.164 m/s.
base: base.yaml
fluid:
  inlet_velocity: 0.164
species:
  - count: 150
  - count: 150
