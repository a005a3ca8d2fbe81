# Coarse O-grid mesh of the tube for quick runs and tests: 4 000 hexahedra.
# Cross-section: a 4 × 4 core square plus four 4 × 4 blocks out to the wall,
# 4·4 + 4·4·4 = 80 cells per layer; 50 layers of 9 mm give 4 000 cells.
# Keys and ranges: cases/README.md (section "Mesh spec keys"). SI units.
diameter: 0.0254      # m, inner diameter of the tube
length: 0.45          # m
core_cells: 4         # cells along a side of the core square
radial_cells: 4       # cells from the core edge to the wall
axial_layers: 50
radial_grading: 1.0   # last (wall) over first radial cell size
core_fraction: 0.4    # core half-width over the radius
