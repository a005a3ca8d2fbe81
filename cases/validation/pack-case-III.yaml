# Validation 4 (dense packing), case III of the paper: 250 alumina + 150 aluminum beads poured into
# the tube without a fluid, exactly as the peer LIGGGHTS runs pour them
# (jobs/bench/peers/liggghts_pour.in): the paper's moduli, a 1e-6 s step, buoyancy-reduced
# gravity and the linear stand-in drag (5.97e-3 N s/m for alumina, 0.335 of it for aluminum),
# species 2 inserted at random in [0, 0.0790] m and species 1 in [0.0890, 0.3788] m
# (33 % solid in the cylinder the centres can reach), 1.0 s of settling.
# jobs/bench/dem.sh pack runs this bed with three seeds in both codes (the same physics through
# tubebed-dem-tool) and reports z_top/D, z_int/D and the solid fraction by the definitions of
# src/dem/bed_metrics.hpp. Experiment (Cúñez & Franklin 2020, Table 3): z_top,ini/D = 5.3, z_int,ini/D = 1.2;
# LIGGGHTS (peers/RESULTS.md): 5.66 / 1.38 (1 seed).
# The step is 8.5 % of the shortest Hertz time at 1 m/s: restitution is then good to about 2.5 %
# (test_dem_restitution), so the case accepts it explicitly, as the peers use it.
# The peer runs give the walls alumina's material; tubebed's default is the particle's own
# (the same for alumina, stiffer for aluminum–wall contacts; the heights do not see it).
name: pack-case-III
mesh:
  spec: ../../mesh/tube-4k.yaml
physics:
  fluid: false
species:
  - name: alumina
    diameter: 0.006
    density: 3690
    youngs_modulus: 3.0e+11
    poisson_ratio: 0.21
    restitution: 0.5
    friction: 0.5
    drag_coefficient: 5.97e-3
    count: 250
    insert_z_min: 0.088972
    insert_z_max: 0.378830
  - name: aluminum
    diameter: 0.0048
    density: 2760
    youngs_modulus: 7.1e+10
    poisson_ratio: 0.34
    restitution: 0.5
    friction: 0.5
    drag_coefficient: 2.0e-3
    count: 150
    insert_z_min: 0.0
    insert_z_max: 0.078972
dem:
  buoyancy_reduced_gravity: true
  stand_in_drag: true
  accept_long_time_step: true
  insertion_seed: 1
time:
  end: 1.0
  dem_dt: 1.0e-6
output:
  monitor_interval: 0.01
