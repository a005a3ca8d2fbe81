# Preset `faithful`: the cheapest numerical settings of the speed-against-accuracy study
# (cases/preview/SPEED-ACCURACY.md, case I at 0.164 m/s) whose bed heights after the inversion
# stay within two run-to-run standard deviations of the finest value of each setting studied.
# The physics stays the paper's (Gidaspow drag, diffusion void fraction of bandwidth 1 d,
# virtual mass); only the numerics change. The inversion time is not held: it moved by 10-26 %
# between neighbouring values of most settings, far beyond its seed-to-seed scatter (0.04 s), so
# no setting is faithful in t_inv by that measure. On the study at the paper's settings
# (cases/paper/SPEED-ACCURACY.md: seed σ 0.028 D and 0.079 D) it is 7.4× cheaper than them, its
# heights within 0.7σ of them and within 1.5σ of the 60 500-cell mesh, the costliest point.
# Apply it after a case file:
#   base: [../paper/II-0.164.yaml, ../presets/faithful.yaml]
# Its keys, and why each (Δ: heights against the finest value, in seed standard deviations
# σ z_top = 0.022 D, σ z_int = 0.063 D):
mesh:
  # 180 cells a layer (18 000 on the paper's tube): Δ 0.5σ / 1.0σ against 32 000 cells, where
  # the preview's 8 000 stood at 5σ / 2.6σ.
  spec: {core_cells: 6, radial_cells: 6, axial_layers: 100}
time:
  fluid_dt: 2.0e-3  # Δ 1.6σ / 1.7σ against 2.5e-4 s
  dem_dt: auto      # the longest DEM step the start-up check allows
dem:
  stiffness_scale: 1.0e-4  # moduli / 10 000: Δ 1.9σ / 0.2σ against / 10 (the stiffest studied)
