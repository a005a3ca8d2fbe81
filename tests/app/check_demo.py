"""The demo's layer inversion, read from its run folder (tests/app/CMakeLists.txt).

Checks, with the reasons for each bound:
- the settled bed at t = 0 is in the wrong order: the mean height of species 1 (alumina)
  above that of species 2 by at least 5 mm (they settle as two layers, 15 mm apart);
- over the last second the order is inverted: species 1's mean height below species 2's by
  at least 10 mm (a mixed bed would give ~0; the inverted demo bed gives ~40 mm);
- over the last 2 s the bed is fully fluidized: the pressure drop across the bed (inlet minus
  outlet p_rgh) is the buoyant bed weight over the tube section within 5 % (measured
  0.2 %; the allowance covers wall friction and the bed's fluctuations, 12 Pa rms);
- every monitor value is finite.
Usage: check_demo.py RUN_DIR
"""
import math
import sys

import h5py
import numpy as np


def main(run_dir):
    failures = []
    with h5py.File(f"{run_dir}/particles.h5", "r") as f:
        steps = sorted((g for g in f if g.startswith("step_") and "time" in f[g].attrs),
                       key=lambda g: f[g].attrs["time"])
        times = np.array([f[g].attrs["time"] for g in steps])
        gaps = []
        for g in steps:
            species = f[g]["species"][()]
            z = f[g]["position"][()][:, 2]
            gaps.append(z[species == 2].mean() - z[species == 1].mean())
        radius = f[steps[0]]["radius"][()]
        species0 = f[steps[0]]["species"][()]
    gaps = np.array(gaps)
    print(f"{len(steps)} snapshots, t = {times[0]:.2f} .. {times[-1]:.2f} s")
    print(f"species 2 minus species 1 mean height: t = 0 {gaps[0] * 1e3:.1f} mm, "
          f"last second {gaps[times >= times[-1] - 1].mean() * 1e3:.1f} mm")
    if not gaps[0] < -0.005:
        failures.append(f"the settled bed is not in the wrong order ({gaps[0] * 1e3:.1f} mm)")
    if not gaps[times >= times[-1] - 1].mean() > 0.010:
        failures.append("the layers did not invert")

    monitor = np.genfromtxt(f"{run_dir}/monitor.csv", delimiter=",", names=True)
    for name in ("pressure_drop", "kinetic_energy", "z_top", "z_int", "mass_imbalance"):
        if not np.all(np.isfinite(monitor[name])):
            failures.append(f"monitor.csv: non-finite {name}")
    fluid_density, g, area = 1000.0, 9.81, math.pi / 4 * 0.0254 ** 2
    densities = {1: 3690.0, 2: 2760.0}
    weight = sum(4 / 3 * math.pi * r ** 3 * (densities[s] - fluid_density) * g
                 for r, s in zip(radius, species0)) / area
    late = monitor["time"] >= monitor["time"][-1] - 2
    drop = monitor["pressure_drop"][late].mean()
    print(f"bed pressure drop over the last 2 s: {drop:.1f} Pa "
          f"(buoyant weight per area {weight:.1f} Pa, {100 * (drop / weight - 1):+.2f} %)")
    if not abs(drop / weight - 1) < 0.05:
        failures.append("the bed pressure drop is not the buoyant weight")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
