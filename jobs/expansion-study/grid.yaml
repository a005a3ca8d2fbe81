# What lifts the paper's beds as plugs instead of fluidizing them (jobs/expansion-study/README.md):
# around I-0.137-preview.yaml, one setting at a time, every point from the same settled bed.
# The inflow ramped over 2 s instead of switched on at once.
coupling.inlet_ramp_time: [2]
# Friction of both species (particle-particle and particle-wall): 0.1 and none, against 0.5.
"species[1].friction,species[2].friction":
  - [0.1, 0.1]
  - [0.0, 0.0]
# The diffusion void fraction's bandwidth: 1 and 0.5 bead diameters against 2.
coupling.bandwidth: [1, 0.5]
# The paper's void fraction model.
coupling.void_fraction: [big_particle]
# The other drag law, at the base's bandwidth and at 1.
coupling.drag: [di_felice]
"coupling.drag,coupling.bandwidth":
  - [di_felice, 1]
