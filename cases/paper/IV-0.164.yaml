# Case IV of the paper (250 beads of species 1 over 250 of species 2) at Ū = 0.164 m/s.
base: base.yaml
fluid:
  inlet_velocity: 0.164
species:
  - count: 250
  - count: 250
