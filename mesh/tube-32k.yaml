# Reference O-grid mesh of the tube, as the paper's OpenFOAM mesh: 32 000 hexahedra.
# Cross-section: an 8 × 8 core square plus four 8 × 8 blocks out to the wall,
# 8·8 + 4·8·8 = 320 cells per layer; 100 layers of 4.5 mm give 32 000 cells.
# Keys and ranges: cases/README.md (section "Mesh spec keys"). SI units.
diameter: 0.0254      # m, inner diameter of the tube
length: 0.45          # m
core_cells: 8         # cells along a side of the core square
radial_cells: 8       # cells from the core edge to the wall
axial_layers: 100
radial_grading: 1.0   # last (wall) over first radial cell size
core_fraction: 0.4    # core half-width over the radius
