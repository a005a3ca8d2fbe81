# The reference scene: layer inversion of a binary bed of spheres fluidized by water in a
# narrow vertical tube (Cúñez & Franklin, Powder Technology 364 (2020) 994–1008), case I
# (150 + 150 beads) at the lower flow rate, Q = 250 l/h. SI units throughout.
# Every key and its default: cases/README.md. Check it with `tubebed check cases/demo.yaml`.
# (Exponents are written as 1.0e-3 so that YAML 1.1 readers such as PyYAML see numbers too.)

name: demo

mesh:
  # 32 000 hexahedra, as the paper's OpenFOAM mesh (D = 25.4 mm, L = 0.45 m).
  # The path is relative to this file's folder.
  spec: ../mesh/tube-32k.yaml

fluid:
  density: 1000          # kg/m³, water
  viscosity: 1.0e-3      # Pa·s, dynamic
  inlet_velocity: 0.137  # m/s, superficial (Re_D = 3481); the paper's second flow rate is 0.164

gravity: [0, 0, -9.81]   # m/s², the tube axis is z, the inlet at the bottom

# Species are numbered from 1 in this order, as in the paper and in the output files.
species:
  - name: alumina        # species 1: the heavier beads, they end at the bottom
    diameter: 0.006      # m (D/d = 4.23)
    density: 3690        # kg/m³
    youngs_modulus: 300.0e+9  # Pa
    poisson_ratio: 0.21
    restitution: 0.5
    friction: 0.5
    count: 150
  - name: aluminum       # species 2: the lighter beads, they start at the bottom
    diameter: 0.0048     # m (D/d = 5.29)
    density: 2760        # kg/m³
    youngs_modulus: 71.0e+9   # Pa
    poisson_ratio: 0.34
    restitution: 0.5
    friction: 0.5
    count: 150

time:
  end: 1.0               # s; the paper's runs cover at least 30 s
  fluid_dt: 5.0e-4       # s, as the paper
  # The paper used 1e-5 s; the Hertz contact time of two alumina beads meeting at 0.5 m/s
  # is about 14 µs, so a step of 1 µs resolves a contact in about 14 steps.
  dem_dt: 1.0e-6         # s

parallel:
  partitioner: slab      # axial slabs: the tube is long and thin
  halo_depth: 1          # cell layers
  ghost_distance: 0      # m; 0: the largest particle diameter (6 mm here)

output:
  directory: ""          # empty: runs/<name> (runs/demo)
  particles_interval: 0.01  # s
  fields_interval: 0.1      # s
  monitor_interval: 0.001   # s
