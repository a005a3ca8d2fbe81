# expect: :3: radial_grading = 0 is out of range: must be in [0.01, 100]
core_cells: 4
radial_grading: 0
