"""Checks the output of a DEM-only run folder: particles.h5 holds the expected number of
snapshots, each with the expected particles (every id once) at increasing times, and
monitor.csv has the expected rows with the fluid columns NaN.
Usage: check_dem_run.py RUN_DIR SNAPSHOTS PARTICLES MONITOR_ROWS"""

import csv
import math
import os
import sys

import h5py
import numpy as np


def main(run_dir, snapshots, particles, monitor_rows):
    problems = []
    with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
        steps = sorted(name for name in f if name.startswith("step_"))
        if len(steps) != snapshots:
            problems.append(f"particles.h5 has {len(steps)} snapshots, expected {snapshots}")
        times = [float(f[name].attrs["time"]) for name in steps]
        if any(b <= a for a, b in zip(times, times[1:])):
            problems.append(f"snapshot times do not increase: {times}")
        if times and times[0] != 0.0:
            problems.append(f"first snapshot at t = {times[0]}, expected the inserted bed at 0")
        for name in steps:
            ids = np.sort(f[name]["id"][()])
            if ids.size != particles or not np.array_equal(ids, np.arange(particles)):
                problems.append(f"{name}: {ids.size} particles, expected ids 0..{particles - 1}")
            if f[name]["position"].shape != (particles, 3):
                problems.append(f"{name}: position has shape {f[name]['position'].shape}")
    if not os.path.exists(os.path.join(run_dir, "particles.xdmf")):
        problems.append("particles.xdmf is missing")
    with open(os.path.join(run_dir, "monitor.csv"), newline="") as handle:
        rows = list(csv.DictReader(handle))
    if len(rows) != monitor_rows:
        problems.append(f"monitor.csv has {len(rows)} rows, expected {monitor_rows}")
    for row in rows:
        for key in ("pressure_drop", "ksp_iterations"):
            if not math.isnan(float(row[key])):
                problems.append(f"{key} = {row[key]} in a run without fluid")
        if not all(math.isfinite(float(row[key])) for key in ("kinetic_energy", "z_top", "z_int")):
            problems.append(f"monitor row at t = {row['time']} is not finite: {row}")
    for problem in problems:
        print("FAILED:", problem)
    if not problems:
        print(f"ok: {snapshots} snapshots of {particles} particles, {monitor_rows} monitor rows")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], *(int(a) for a in sys.argv[2:])))
