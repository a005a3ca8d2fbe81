# The preview study (issue 8, jobs/speed-accuracy/run.sh --preview): around preview-base.yaml
# (case I at 0.164 m/s, preview settings: 8 000 cells, fluid step 5e-4 s, moduli / 1000 with a
# DEM step of 1.25e-5 s, diffusion void fraction of bandwidth 1, Gidaspow drag, seed 1), one
# setting changed at a time. Entries in the order they run, the cheapest first, so that a
# study cut short still has its scatter and most of its axes: a key given twice is one axis
# whose costlier values run later (jobs/sweep.py).
#
# Run-to-run scatter: seeds 2 and 3 with the base's seed 1 differ only in the random insertion.
dem.insertion_seed: [2, 3]
# Fluid step around 5e-4 s; each a whole multiple of the DEM step (1.25e-5 s).
time.fluid_dt: [1.0e-3, 2.0e-3]
# Mesh: the cross-section at the paper's 100 layers of 4.5 mm, from 4 500 cells to the paper's
# 32 000 against the base's 8 000 (core_cells² + 4·core_cells·radial_cells a layer).
mesh.spec:
  - {diameter: 0.0254, length: 0.45, core_cells: 3, radial_cells: 3, axial_layers: 100}
# Contact stiffness, both species by the same factor against the base's / 1000: / 10000, / 100
# and / 10, each with the largest DEM step the start-up check allows in whole sub-steps of
# 5e-4 s (limits 4.70e-5, 7.450e-6 and 2.966e-6 s: 11, 68 and 169 sub-steps).
"species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt":
  - [3.0e+07, 7.1e+06, 4.545454545454545e-05]
# The base again (seed 1), with monitor.csv's cpu_time: the first points ran before the column
# existed, and on one rank a repeat must give the same bed (the cost may differ).
dem.insertion_seed: [1]
# Void fraction: the paper's model against the base's diffusion, and the diffusion bandwidth
# (in diameters of the larger bead) around the base's 1.
coupling.void_fraction: [big_particle]
coupling.bandwidth: [0.5, 2]
# Drag law: Di Felice against the paper's Gidaspow (jobs/expansion-study: the heights follow
# the drag law's own fluidized expansion).
coupling.drag: [di_felice]
# DEM sub-steps per fluid step at the preview moduli: 27 (5e-4 s / 27, the largest step the
# start-up check allows: 0.1 of the alumina-alumina Hertz time at 1 m/s, 1.871e-5 s) and 80,
# against the base's 40.
time.dem_dt: [1.8518518518518518e-05, 6.25e-06]
# Pressure tolerance (normalised residual) against the base's 1e-6: the coupled steps take
# 13-19 pressure V-cycles, most of them on the final corrector, whose residual starts near 1e-2.
fluid.pressure_tolerance: [1.0e-5, 1.0e-4]
# The costlier values of the axes above.
time.fluid_dt: [2.5e-4]
"species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt":
  - [3.0e+09, 7.1e+08, 7.352941176470588e-06]
mesh.spec:
  - {diameter: 0.0254, length: 0.45, core_cells: 6, radial_cells: 6, axial_layers: 100}
  - {diameter: 0.0254, length: 0.45, core_cells: 8, radial_cells: 8, axial_layers: 100}
"species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt":
  - [3.0e+10, 7.1e+09, 2.958579881656805e-06]
# The paper's own moduli (E / 1; limit 1.18e-6 s: 424 sub-steps of 5e-4 s). Added after the
# first campaign and run alone (cases/preview/SPEED-ACCURACY.md, "The paper's moduli").
"species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt":
  - [3.0e+11, 7.1e+10, 1.179245283018868e-06]
