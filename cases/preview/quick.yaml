# A quick preview of the paper's runs: the same beds, water, inflow and forces with the cost
# cut where the stability map (tests/stability/STABILITY.md) and the demo show it still holds:
# moduli softened 1000x with the DEM step the time-step check allows at them (40 sub-steps of
# the fluid step instead of 500), and a cross-section of 80 cells (4.5 mm layers as the paper's
# mesh; cells of 0.5–0.9 bead diameters). Not the paper's settings: its bed heights are a first
# look, to be confirmed by the runs of cases/paper/ (jobs/paper.sh).
# Use it as the base after a run's own file:  jobs/paper.sh --preview
mesh:
  spec: {diameter: 0.0254, length: 0.45, core_cells: 4, radial_cells: 4, axial_layers: 100}
species:
  - youngs_modulus: 300.0e+6
  - youngs_modulus: 71.0e+6
time:
  dem_dt: 1.25e-5
