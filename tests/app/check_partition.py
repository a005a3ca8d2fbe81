"""Partition independence of a coupled run: the same case on 1 rank, 2 slab ranks and 2 METIS
ranks (tests/app/CMakeLists.txt). Usage: check_partition.py REFERENCE_DIR OTHER_DIR...

- First 20 coupling steps (coupling.csv): the particles' mean height agrees to 1e-8 relative
  (coupling.csv prints 9 significant digits: 1e-9 is its resolution) and their mean vertical
  velocity to 1e-6 m/s, the inlet pressure to 1e-4 relative. Not to
  the last bit: the pressure solver stops at its tolerance (1e-6 absolute, 1e-2 relative on
  the first corrector) and its iterates depend on the partition through the preconditioner
  and the reduction order, so the pressure differs at that level; every other sum is the
  same up to reduction order. The bounds are those tolerances carried through one step's
  forces, with a factor 10 of room (measured: mean z 1.2e-9, mean v_z 5e-10 m/s, inlet
  p_rgh 1.4e-6 and 2.1e-6 for slab and METIS).
- A run with the measured load balance (its log says "rebalanced"): over the first 60 steps,
  across its first rebuild on new cuts (after step 25) and the trial's verdict (step 45), it
  may differ from the reference at most 10 times as much as the 2-rank slab run does over the
  same steps (floors: a tenth of the 20-step bounds). A rebuild takes the loop's whole state, so
  only the partition changes, and partition differences grow by themselves after 40 steps
  (measured, slab: mean z 2.4e-9, v_z 5.6e-8 m/s, inlet p 1.2e-4 by step 60; the balanced run
  1.2e-8, 1.1e-7, 1.9e-4 with two rebuilds): a rebuild that lost state (contact history, held
  forces, the previous velocity) has to stand out from that partition noise by a factor 10 to
  fail it. Its log must show the rebuild, or the check would test nothing.
- A run whose DEM sub-steps run on slabs of their own (parallel.dem_partition: particles; its
  log names the DEM's cuts, which must differ from the fluid's halves): the same bounds as the
  2-rank runs. The particles go there and back every fluid step, so their order in the store
  changes, and with it the order of the sums over particles (round-off, like a partition).
- The whole run (monitor.csv, last 0.1 s): the mean z_top and z_int agree within 2 % (the
  issue's bound): by then the DEM's chaos has amplified those differences into a different
  but statistically equal bed. Not for the run with the measured load balance: it moves its
  cuts after wall-clock timings, 7 to 12 times in the run, so its late bed is a new draw each
  time (eight runs: z_int −2.08 % to +0.88 %, z_top −0.06 % to 0.00 %). It would fail the
  bound now and then whatever the code. Its heights are printed, and what it tests, a rebuild
  that keeps the state, is the 60-step check above.
"""
import sys

import numpy as np


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def main(reference, others):
    failures = []
    ref_monitor = read(f"{reference}/monitor.csv")
    late = ref_monitor["time"] >= ref_monitor["time"][-1] - 0.1
    ref_heights = {k: ref_monitor[k][late].mean() for k in ("z_top", "z_int")}
    all_ref_steps = read(f"{reference}/coupling.csv")

    def deviations(other, count):
        ref_steps = all_ref_steps[:count]
        steps = read(f"{other}/coupling.csv")[:count]
        dz = np.max(np.abs(steps["mean_z"] / ref_steps["mean_z"] - 1))
        dv = np.max(np.abs(steps["mean_vz"] - ref_steps["mean_vz"]))
        dp = np.max(np.abs(steps["inlet_pressure"] - ref_steps["inlet_pressure"]) /
                    np.maximum(np.abs(ref_steps["inlet_pressure"]), 1.0))
        return np.array([dz, dv, dp])

    tolerance = np.array([1e-8, 1e-6, 1e-4])  # mean z (relative), mean v_z (m/s), inlet p
    for other in others:
        with open(f"{other}/log.txt", encoding="utf-8") as handle:
            balanced = "rebalanced" in handle.read()
        if "balanced" in other and not balanced:
            failures.append(f"{other}: the log shows no rebalance")
        if "demslabs" in other:
            with open(f"{other}/log.txt", encoding="utf-8") as handle:
                cuts = [line for line in handle if "sub-steps on slabs of their own" in line]
            # The DEM's own slabs must differ from the fluid's halves, or nothing migrated.
            if not cuts or all("[0,25) [25,50)" in line for line in cuts):
                failures.append(f"{other}: the log shows no DEM slabs apart from the fluid's")
        count = 60 if balanced else 20
        found = deviations(other, count)
        if balanced:
            slab = [o for o in others if o.endswith("slab")]
            bound = 10 * np.maximum(deviations(slab[0], count), tolerance / 10) if slab else tolerance
        else:
            bound = tolerance
        print(f"{other}: first {count} steps: mean z {found[0]:.2e} (relative), mean v_z "
              f"{found[1]:.2e} m/s, inlet p_rgh {found[2]:.2e} (relative); bounds "
              f"{bound[0]:.1e}, {bound[1]:.1e}, {bound[2]:.1e}")
        if not np.all(found < bound):
            failures.append(f"{other}: the first {count} steps differ beyond the bounds")
        monitor = read(f"{other}/monitor.csv")
        late = monitor["time"] >= monitor["time"][-1] - 0.1
        for key, value in ref_heights.items():
            mine = monitor[key][late].mean()
            print(f"{other}: mean {key} over the last 0.1 s {mine:.5f} m, reference "
                  f"{value:.5f} m ({100 * (mine / value - 1):+.2f} %)"
                  + (" (not checked: cuts after wall-clock timings)" if balanced else ""))
            if not balanced and not abs(mine / value - 1) < 0.02:
                failures.append(f"{other}: {key} differs by more than 2 %")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2:]))
