# Preset `fast`: cheap settings from the speed-against-accuracy study (cases/preview/
# SPEED-ACCURACY.md) whose bed heights after the inversion stay within 10 % of the experiment
# on the study's case I at 0.164 m/s (z_top -2.9 %, z_int +6.9 %), and on 6 of the paper's 9
# runs (means -0.9 % and +6.2 %; the interface at 0.137 m/s stands high: cases/presets/README.md).
# All nine finish and invert. On the study at the paper's settings (cases/paper/SPEED-ACCURACY.md)
# it is 14× cheaper than them and the only point within 10 % (-1.8 %, +7.7 %). Case II's whole
# run with 21 s of flow takes 76 s on 2 ranks here (END=21 jobs/bench/preset.sh fast II-0.137 2).
# Apply it after a case file with the real materials:
#   base: [../paper/II-0.164.yaml, ../presets/fast.yaml]
# Its keys, and why each:
mesh:
  # 80 cells a layer (8 000 on the paper's tube, the preview's mesh; 4 500 moved the heights by
  # +2.5 % and +1.3 % in the study): merged into the case's inline spec; a case whose spec is a file
  # takes these with the spec's defaults (the paper's 25.4 mm × 0.45 m tube).
  spec: {core_cells: 4, radial_cells: 4, axial_layers: 100}
time:
  fluid_dt: 2.0e-3  # 4 times the paper's (heights within 0.8 % of the study's base at it)
  dem_dt: auto      # the longest DEM step the start-up check allows at the softened moduli
dem:
  # Every Young's modulus / 1000: a DEM step of 1.87e-5 s, not 1e-6. At / 10 000 (4.65e-5 s)
  # the full inflow pressed case II's held bed into a plug whose beads overlapped by 0.1 r (the
  # overlap guard) 0.37 s into the flow; at / 1000 the largest overlap stays at 0.012 r. The
  # study's heights do not depend on the moduli from / 10 000 to / 1 (cases/presets/README.md).
  stiffness_scale: 1.0e-3
coupling:
  drag: di_felice   # with Gidaspow's the study's heights stood 17-26 % above the experiment
  # The drag's -beta v_p implicit in every DEM sub-step. Held explicitly over a fluid step of
  # 2e-3 s on this mesh (as CFDEM, and the paper's settings), the pressure drop of case II's
  # first second of flow swung by +-6 kPa about the bed's 1.7 kPa and grew until beads met at
  # the overlap guard (cases/presets/README.md); semi-implicit, it swung by +-0.5 kPa.
  drag_treatment: semi_implicit
output:
  particles_interval: 0.05  # s: 20 snapshots a second instead of 100 (a fifth of the output)
