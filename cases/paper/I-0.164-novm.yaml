# Case I at Ū = 0.164 m/s without the virtual mass force, as the paper ran it to show the
# force's effect.
base: I-0.164.yaml
coupling:
  virtual_mass: false
