# Case IV of the paper (250 beads of species 1 over 250 of species 2) at Ū = 0.164 m/s.
base: base.yaml
fluid:
  inlet_velocity: 0.164
species:
  - count: 250
  - count: 250
# 500 beads in loose columns at the default solid fraction 0.3 would reach z = 0.46 m, above
# the 0.45 m tube: insert them a little denser.
dem:
  insertion_solid_fraction: 0.35
