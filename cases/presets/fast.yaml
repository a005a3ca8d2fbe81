# Preset `fast`: the cheapest settings of the speed-against-accuracy study (cases/preview/
# SPEED-ACCURACY.md) whose bed heights stay within 10 % of the experiment. Apply it after a
# case file with the real materials:
#   base: [../paper/II-0.164.yaml, ../presets/fast.yaml]
# or: tubebed run CASE.yaml --set ... (each key below). Its keys, and why each:
mesh:
  # 80 cells a layer (8 000 on the paper's tube, the preview's mesh; 4 500 moved the heights by
  # 3-4 %): merged into the case's inline spec; a case whose spec is a file takes these with the
  # spec's defaults (the paper's 25.4 mm × 0.45 m tube).
  spec: {core_cells: 4, radial_cells: 4, axial_layers: 100}
time:
  fluid_dt: 2.0e-3  # 4 times the paper's: the Courant number stays below 0.3
  dem_dt: auto      # the longest DEM step the start-up check allows at the softened moduli
dem:
  stiffness_scale: 1.0e-4  # every Young's modulus / 10 000: a DEM step of 4.7e-5 s, not 1e-6
coupling:
  drag: di_felice   # Gidaspow's expansion puts every height 17-25 % above the experiment
output:
  particles_interval: 0.05  # s: 20 snapshots a second instead of 100 (a fifth of the output)
