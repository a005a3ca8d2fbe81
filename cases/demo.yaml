# A short layer inversion: the scene of Cúñez & Franklin (Powder Technology 364 (2020)
# 994–1008) scaled down so that it runs in a few minutes on a 2-core laptop. 60 alumina beads
# start on top of 60 aluminum beads in water in the 25.4 mm tube; after settling in still
# water the inflow starts at t = 0 and within about 3 s the heavier alumina ends at the
# bottom. What differs from the paper's runs (cases/paper/) and why:
#   - 60 + 60 beads instead of 150 + 150, in a 0.15 m tube on a coarse 2 720-cell mesh;
#   - Young's moduli softened 1000 times, so that the DEM step is 12.5 µs instead of 1 µs
#     (the contacts stay short: the Hertz contact time is 0.2 ms, still well below the
#     fluid step's 0.5 ms and far below the bed's seconds);
#   - the higher of the paper's two flow rates (Q = 300 l/h, 0.164 m/s).
# Every key and its default: cases/README.md. Check it with `tubebed check cases/demo.yaml`.
# (Exponents are written as 1.0e-3 so that YAML 1.1 readers such as PyYAML see numbers too.)

name: demo

mesh:
  spec:                  # 80 cells per layer x 34 layers (cells ~2.5 mm across, 4.4 mm tall)
    diameter: 0.0254     # m
    length: 0.15         # m
    core_cells: 4
    radial_cells: 4
    axial_layers: 34

fluid:
  density: 1000          # kg/m³, water
  viscosity: 1.0e-3      # Pa·s, dynamic
  inlet_velocity: 0.164  # m/s, superficial (Re_D = 4177)

gravity: [0, 0, -9.81]   # m/s², the tube axis is z, the inlet at the bottom

# Species are numbered from 1 in this order, as in the paper and in the output files.
species:
  - name: alumina        # species 1: the heavier beads, they end at the bottom
    diameter: 0.006      # m (D/d = 4.23)
    density: 3690        # kg/m³
    youngs_modulus: 300.0e+6  # Pa (the paper's 300 GPa / 1000)
    poisson_ratio: 0.21
    restitution: 0.5
    friction: 0.5
    count: 60
  - name: aluminum       # species 2: the lighter beads, they start at the bottom
    diameter: 0.0048     # m (D/d = 5.29)
    density: 2760        # kg/m³
    youngs_modulus: 71.0e+6   # Pa (the paper's 71 GPa / 1000)
    poisson_ratio: 0.34
    restitution: 0.5
    friction: 0.5
    count: 60

time:
  settle: 1.0            # s at most in still water before the inflow (ends once at rest)
  end: 6.0               # s of flow
  fluid_dt: 5.0e-4       # s, as the paper
  dem_dt: 1.25e-5        # s, 0.067 of the shortest Hertz contact time at 1 m/s

coupling:
  inlet_ramp_time: 0.05  # s, the inflow switched on over 100 fluid steps
  # The void fraction smoothed over 1 bead diameter (the default), as the paper runs: at 2 a
  # bed in this tube can lock into a packed plug that the smoothing makes look fluidized
  # (jobs/expansion-study); one seed in three did here.
  bandwidth: 1

parallel:
  partitioner: slab      # axial slabs: the tube is long and thin

output:
  directory: ""          # empty: runs/<name> (runs/demo)
  particles_interval: 0.05  # s
  fields_interval: 0.5      # s
  monitor_interval: 0.01    # s
