"""support: what carries the bed, and whether it is fluidized, jammed or split into plugs,
over a window of the run (default: its second half), for one or more runs side by side.

- Δp/W: the mean pressure drop across the tube (monitor.csv) over the buoyant weight of the
  beads per tube area, Σ(ρ_p − ρ_f) g V_p / A. A fluidized bed is carried by the fluid
  (≈ 1, plus the empty tube's few pascals); above 1 the fluid pushes harder than the weight
  and the walls hold the rest by friction, as a plug pushed up the tube.
- mobility: the rms bead speed over the window's snapshots, and the share of bead-snapshots
  slower than 1 mm/s (a fluidized bed of these beads moves at cm/s).
- gaps: in each snapshot, the longest stretch of the column below z_top where the solid
  fraction of 2 mm slices stays under 0.05, over D; its mean over the window, and the share of
  snapshots with a gap longer than D/2.
- state: "jammed" when more than half of the bead-snapshots are at rest, "plugs" when a gap
  longer than D/2 is there in more than half of the snapshots, "fluidized" otherwise."""

import math
import os

import numpy as np

from . import bedheights, common, geometry
from .runio import Run, RunError, read_particles

SLICE = 2.0e-3  # m, the slices of the gap search (a third of the larger bead)
AT_REST = 1.0e-3  # m/s
EMPTY = 0.05  # solid fraction of a slice counted as a gap


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="RUN_DIR", nargs="+", help="run folders")
    parser.add_argument("--after", type=float, default=None,
                        help="start of the window, s after the flow start (default: half of "
                             "the run)")
    parser.add_argument("--out", default=None, help="output folder (default FIRST_RUN/post)")
    common.add_earlier_argument(parser)


def analyse(run_dir, after=None):
    run = Run(run_dir)
    particles = read_particles(run.path("particles.h5"), columns=("position", "velocity"))
    flow_start = run.flow_start()
    times = particles.times
    end = float(times[-1])
    start = flow_start + (after if after is not None else 0.5 * (end - flow_start))
    window = np.flatnonzero(times >= start - 1e-12)
    area = run.tube_area()
    diameter = run.tube_diameter()
    rho_f, g = run.fluid_density(), run.gravity()
    density = {k + 1: float(s.get("density", math.nan)) for k, s in enumerate(run.species())}
    rho_p = np.array([density.get(int(k), math.nan) for k in particles.species])
    weight = float(np.sum((rho_p - rho_f) * g * geometry.sphere_volume(particles.radius))) / area

    monitor = run.monitor()
    if monitor is None or "pressure_drop" not in monitor:
        raise RunError(f"{run_dir}: no monitor.csv with a pressure_drop column (a coupled run's)")
    in_window = monitor["time"] >= start - 1e-12
    pressure = monitor["pressure_drop"][in_window]
    support = float(np.mean(pressure)) / weight if pressure.size else math.nan

    speeds, gaps = [], []
    for t in window:
        v = particles.columns["velocity"][t]
        z = particles.position[t, :, 2]
        present = np.isfinite(z)
        speeds.append(np.linalg.norm(v[present], axis=1))
        top, _ = bedheights.bed_heights(z[present], particles.radius[present],
                                        particles.species[present])
        edges = np.arange(0.0, top + SLICE, SLICE)
        solid = geometry.slice_volumes(edges, z[present], particles.radius[present]).sum(axis=1)
        empty = solid / (area * SLICE) < EMPTY
        longest = run_length = 0
        for flag in empty:
            run_length = run_length + 1 if flag else 0
            longest = max(longest, run_length)
        gaps.append(longest * SLICE / diameter)
    speeds = np.concatenate(speeds) if speeds else np.array([math.nan])
    gaps = np.asarray(gaps if gaps else [math.nan])
    at_rest = float(np.mean(speeds < AT_REST))
    with_gap = float(np.mean(gaps > 0.5))
    state = "jammed" if at_rest > 0.5 else "plugs" if with_gap > 0.5 else "fluidized"
    return {"run": os.path.basename(os.path.normpath(run_dir)), "window": (start, end),
            "support": support,
            "rms_speed": float(np.sqrt(np.mean(speeds ** 2))), "at_rest": at_rest,
            "gap": float(np.mean(gaps)), "with_gap": with_gap, "state": state,
            "snapshots": int(window.size)}


def main(args):
    out = args.out or os.path.join(args.run_dir[0], "post")
    os.makedirs(out, exist_ok=True)
    rows = [analyse(d, args.after) for d in args.run_dir]
    earlier = common.earlier_rows(getattr(args, "earlier", None), "support.csv", {r["run"] for r in rows})
    if earlier:
        rows = sorted(rows + [{"run": r["run"], "window": (r["window_start_s"], r["window_end_s"]),
                               "support": r["dp_over_weight"], "rms_speed": r["rms_speed_m_s"],
                               "at_rest": r["share_at_rest"], "gap": r["mean_longest_gap_D"],
                               "with_gap": r["share_with_gap"], "state": r["state"]}
                              for r in earlier], key=lambda r: r["run"])
    header = ["run", "window_start_s", "window_end_s", "dp_over_weight", "rms_speed_m_s",
              "share_at_rest", "mean_longest_gap_D", "share_with_gap", "state"]
    common.write_csv(os.path.join(out, "support.csv"), header,
                     [(r["run"], r["window"][0], r["window"][1], r["support"], r["rms_speed"],
                       r["at_rest"], r["gap"], r["with_gap"], r["state"]) for r in rows])
    lines = ["| run | window (s) | Δp/W | rms speed (m/s) | at rest | longest gap / D "
             "| snapshots with a gap > D/2 | state |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['window'][0]:.1f}–{r['window'][1]:.1f} "
                     f"| {r['support']:.3f} | {r['rms_speed']:.4f} | {100 * r['at_rest']:.0f} % "
                     f"| {r['gap']:.2f} | {100 * r['with_gap']:.0f} % | {r['state']} |")
    markdown = "\n".join(lines) + "\n"
    with open(os.path.join(out, "support.md"), "w", encoding="utf-8") as handle:
        handle.write(markdown)
    common.print_summary("support", [f"{r['run']}: {r['state']}, Δp/W {r['support']:.3f}, "
                                     f"{100 * r['at_rest']:.0f} % of beads at rest, longest gap "
                                     f"{r['gap']:.2f} D ({r['window'][0]:.1f}–"
                                     f"{r['window'][1]:.1f} s)" for r in rows]
                         + [f"table {os.path.join(out, 'support.md')}"])
    return {"rows": rows, "markdown": markdown, "tables": [os.path.join(out, "support.csv")]}

