# The speed-against-accuracy study (issue 8): around paper-base.yaml (cases/paper/I-0.164.yaml,
# the paper's settings: 32 000 cells, fluid step 5e-4 s, real moduli with a DEM step of 1e-6 s,
# diffusion void fraction of bandwidth 1, insertion seed 1; 15 s of flow), one setting changed
# at a time (jobs/sweep.py --one-at-a-time; the base point is the paper's setting itself, so no
# entry repeats a base value). Driver: jobs/speed-accuracy/run.sh; README.md next to this file.
# The points run in the file's order, the cheapest first (a key given twice is one axis whose
# costlier values run later), so that a study cut short has its scatter and most axes.
#
# Mesh: the cross-section refined at the paper's 100 layers of 4.5 mm; with the base's
# 8 core × 8 radial (32 000 cells) four meshes of 8 000, 18 000, 32 000 and 60 500 cells
# (core_cells² + 4·core_cells·radial_cells cells a layer).
# Run-to-run scatter: the base (seed 1) and seeds 2 and 3 differ only in the random insertion.
dem.insertion_seed: [2, 3]
# Fluid step around the paper's 5e-4 s; each a whole multiple of the base DEM step (1e-6 s).
time.fluid_dt: [2.0e-3, 1.0e-3]
# Softer contacts, both species by the same factor (E/10, E/100, E/1000; the base is the real
# E), each with the largest DEM step the run's start-up check allows that divides the fluid
# step into whole sub-steps. The limit is 0.1 of the shortest Hertz time at 1 m/s
# (src/dem/timestep.cpp; alumina on alumina decides): 2.966e-6, 7.450e-6 and 1.871e-5 s,
# hence 5e-4 s / 169, / 68 and / 27 (tests/jobs/test_sweep.py checks every point against it).
"species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt":
  - [3.0e+08, 7.1e+07, 1.8518518518518518e-05]
  - [3.0e+09, 7.1e+08, 7.352941176470588e-06]
  - [3.0e+10, 7.1e+09, 2.958579881656805e-06]
# Mesh: the cross-section refined at the paper's 100 layers of 4.5 mm; with the base's
# 8 core × 8 radial (32 000 cells) four meshes of 8 000, 18 000, 32 000 and 60 500 cells
# (core_cells² + 4·core_cells·radial_cells cells a layer).
mesh.spec:
  - {diameter: 0.0254, length: 0.45, core_cells: 4, radial_cells: 4, axial_layers: 100}
  - {diameter: 0.0254, length: 0.45, core_cells: 6, radial_cells: 6, axial_layers: 100}
# Void fraction: the paper's model (big_particle) against the base's diffusion, and the
# diffusion bandwidth (in diameters of the larger bead) around the base's 1 (2 lets plugs form:
# jobs/expansion-study).
coupling.void_fraction: [big_particle]
coupling.bandwidth: [0.5, 2]
# DEM sub-steps per fluid step at the real moduli: 424 (5e-4 s / 424, the largest step the
# check allows: limit 1.181e-6 s), and later 1000 and 2000 against the base's 500.
time.dem_dt: [1.1792452830188679e-06]
# The costliest points last: the finest mesh, the shortest fluid step, the most sub-steps.
mesh.spec:
  - {diameter: 0.0254, length: 0.45, core_cells: 11, radial_cells: 11, axial_layers: 100}
time.fluid_dt: [2.5e-4]
time.dem_dt: [5.0e-07, 2.5e-07]
