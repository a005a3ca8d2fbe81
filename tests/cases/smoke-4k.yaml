# A scene for `tubebed selftest` only: its 1000 beads overflow the tube as a run would insert
# them, and `tubebed run` (and `check`) refuse it for that.
# The smallest scene that exercises every communication path: the 4 000-cell test tube with
# the paper's two species, 500 + 500 particles spread over the tube so that every cut has ghosts.
name: smoke-4k
mesh:
  spec: ../../mesh/tube-4k.yaml
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 3.0e11
    poisson_ratio: 0.21
    count: 500
  - name: aluminum
    diameter: 0.0048
    density: 2760
    youngs_modulus: 7.1e10
    poisson_ratio: 0.34
    count: 500
time:
  end: 0.01
