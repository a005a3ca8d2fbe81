# Validation 3: a static porous plug, ε = 0.45 over 0.05 m (z = 0.05–0.10 m, tanh edges of
# 2.5 mm), K from the Ergun law with d = 2 mm, u_p = 0, slip wall (no Brinkman layer).
# Documentation of test_fluid_porous (ctest -R porous): the inlet-to-outlet pressure drop is
# within 1 % of ∫ Ergun(ε(z), Ū) dz for Ū = 0.005, 0.02, 0.05 m/s. Measured ratios 0.9990,
# 0.9989, 0.9989. With a no-slip wall the drop is 0.38 % higher (Ū = 0.02); a sharp-edged
# plug loses ≈ half a cell of drop at each edge (0.988 of Ergun with 1.25 mm cells: a sharp
# jump of the drag is first order in a collocated scheme).
name: porous
mesh:
  diameter: 0.0254
  length: 0.15
  core_cells: 4
  radial_cells: 4
  axial_layers: 120
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.02   # also 0.005 and 0.05
  slip_wall: true
porous_plug:             # prescribed in the test; no case-file keys for it
  void_fraction: 0.45
  from: 0.05
  to: 0.10
  edge_width: 2.5e-3
  grain_diameter: 2.0e-3
time:
  fluid_dt: 0.01         # s; 40 steps (the plug flow is set by continuity at once)
