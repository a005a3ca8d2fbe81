# The settings every run of the paper shares (Cúñez & Franklin, Powder Technology 364 (2020)
# 994–1008: tube, water, beads, time steps, forces). The run files next to this one take it
# as `base:` and set only the bed and the inflow. Every key and its default: ../README.md.

mesh:
  spec: ../../mesh/tube-32k.yaml   # 32 000 hexahedra, as the paper's mesh (D = 25.4 mm, L = 0.45 m)

fluid:
  density: 1000          # kg/m³, water
  viscosity: 1.0e-3      # Pa·s
  inlet_velocity: 0.137  # m/s; each run sets its own (0.137 or 0.164)

gravity: [0, 0, -9.81]

species:
  - name: alumina        # species 1, starts on top and ends at the bottom
    diameter: 0.006
    density: 3690
    youngs_modulus: 300.0e+9
    poisson_ratio: 0.21
    restitution: 0.5
    friction: 0.5
    count: 150
    # Held where it was inserted until the aluminum layer below has landed (0.5 s for 250 beads),
    # as the experiment poured its layers one after the other: released together, the faster
    # alumina overtakes the last aluminum beads and mixes into the interface (9-18 beads on the
    # wrong side at rest, z_int,ini 1.44 D in case III against 1.25 D in case I with the same
    # aluminum layer; held, 0-1 bead and the same z_int,ini in cases II and IV).
    release_time: 0.6
  - name: aluminum       # species 2, starts at the bottom
    diameter: 0.0048
    density: 2760
    youngs_modulus: 71.0e+9
    poisson_ratio: 0.34
    restitution: 0.5
    friction: 0.5
    count: 150

time:
  settle: 3.0            # s, at most: free fall and settling in still water (ends at rest)
  rest_velocity: 0.005   # m/s, rms particle speed of "at rest"
  end: 30.0              # s of flow after the inflow starts (the paper: at least 30 s)
  fluid_dt: 5.0e-4       # s, as the paper
  # The paper's 1e-5 s is unstable at E = 300 GPa; 1e-6 s is what the time-step check allows
  # (0.1 of the alumina–alumina Hertz time at 1 m/s).
  dem_dt: 1.0e-6

coupling:
  drag: gidaspow         # as the paper
  # The diffusion void fraction's bandwidth, in bead diameters (the default). At 2 the beds of
  # this tube rise as packed plugs with empty gaps between them: smoothed over 1.4 d, a plug's
  # packing (ε ≈ 0.42) looks fluidized to the drag (ε ≈ 0.6, where Gidaspow's force equals the
  # weight), so nothing pushes it apart. At 1 (and 0.5) the beds fluidize and case I's height
  # after the inversion is the drag law's own fully fluidized value (jobs/expansion-study).
  bandwidth: 1
  virtual_mass: true     # C_vm = 0.5, as the code the paper ran
  pressure_gradient_force: true
  viscous_force: true

parallel:
  # The bed fills the lower fluid slab: its DEM sub-steps run on slabs cut by particle count
  # (on 2 ranks: 80 instead of 88.5 wall s per simulated second of case II, jobs/bench/README.md).
  dem_partition: particles

output:
  particles_interval: 0.01  # s
  fields_interval: 0.1      # s
  monitor_interval: 0.01    # s
