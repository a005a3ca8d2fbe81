# The expansion study's base: case I at 0.137 m/s with the quick preview's settings
# (cases/preview/quick.yaml: moduli / 1000, 8 000 cells), 8 s of flow, at the default void
# fraction bandwidth of 2 bead diameters (the paper base has since taken 1, from this study).
base: [../../cases/paper/I-0.137.yaml, ../../cases/preview/quick.yaml]
name: expansion-I-0.137
coupling:
  bandwidth: 2
time:
  end: 8.0
output:
  particles_interval: 0.05
