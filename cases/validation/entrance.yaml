# Validation 2: entrance flow at Re_D = 3481 (the paper's inlet), laminar, ε = 1, from a plug
# start, Δt = 5e-4 s for 2 s. Documentation of test_fluid_entrance (ctest -R entrance), which
# runs it on the 4 000-cell tube (mesh/tube-4k.yaml) and compares the area-mean inlet pressure
# and u_z on the axis at z = 0.1, 0.2, 0.4 m every 0.1 s with pisoFoam on the same mesh and
# settings (tests/unit/fluid/data/pisofoam_entrance_4k.txt, produced by
# jobs/bench/peers/pisofoam_tube.sh), within 3 %. Measured: largest difference 0.30 % (inlet
# p) and 0.32 % (u_z); inlet p at 2 s 8.85 Pa (pisoFoam 8.86 Pa; Shah's developing-flow value
# at steady state ≈ 9.8 Pa: at 2 s the flow is still developing). With the pressure solved to
# a relative 1e-12 the mass imbalance per step stays ≤ 2.3e-16 of the through-flow; at these
# production tolerances it is ≤ 5e-10 (reported, not asserted).
name: entrance
mesh:
  spec: ../../mesh/tube-4k.yaml
fluid:
  density: 1000
  viscosity: 1.0e-3
  inlet_velocity: 0.137
  convection: linear     # as the peer's Gauss linear
  pressure: {absolute_tolerance: 1.0e-6, relative_tolerance: 0.01, final_relative_tolerance: 0}
  momentum: {absolute_tolerance: 1.0e-5}
  n_correctors: 2
time:
  end: 2.0
  fluid_dt: 5.0e-4
