# The paper's case I bed (150 + 150 beads) at 0.137 m/s on a short coarse tube with moduli
# softened 1000x, from the insertion: the partition test runs it on 1 rank, 2 slab ranks and
# 2 METIS ranks (tests/app/CMakeLists.txt, check_partition.py).
base: ../../cases/paper/I-0.137.yaml
mesh:
  spec: {diameter: 0.0254, length: 0.25, core_cells: 4, radial_cells: 4, axial_layers: 50}
species:
  - {youngs_modulus: 3.0e+8, release_time: 0}  # no settling stage: both species fall at once
  - {youngs_modulus: 7.1e+7}
dem:
  insertion_solid_fraction: 0.4
time:
  settle: 0
  end: 0.5
  dem_dt: 1.25e-5
output:
  particles_interval: 0.05
  fields_interval: 0.25
  monitor_interval: 0.005
parallel:
  dem_partition: fluid  # the layouts test the fluid's partitions; `demslabs` sets particles
