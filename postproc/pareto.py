"""pareto: speed against accuracy over the points of a sweep (jobs/sweep.py OUT_DIR).

SWEEP_DIR holds points.csv and one folder per point (case.yaml; after a run log.txt,
monitor.csv, particles.h5 and DONE). For every finished point (DONE present):

- cost: wall seconds per simulated second of the flow stage, from monitor.csv (wall_time and
  time of the last row minus the first; over a restart, whose clock starts again, the wall
  time of each segment is added up, its start-up included), and core-seconds per simulated
  second (× the rank count that log.txt states, "on N ranks", of the last segment), and CPU
  seconds per simulated second (monitor.csv's cpu_time, all ranks, segments added up like the
  wall time; NaN for runs written before the column existed): on a machine shared with other
  jobs the wall time grows with their load, the CPU time much less;
- accuracy: the relative differences (simulated − expected)/expected of the final bed heights
  z_top and z_int (time means after the inversion, as `compare` computes them) and of t_inv
  (as `inversion` defines it), against the experiment (the row of the point's bed and Ū in the
  table of `compare`; a table without a t_inv column, as the paper's Table 3, gives no t_inv
  error) and against a reference point (--reference NAME; default the finished point with the
  largest cost, by --cost where every finished point has it, else by wall time: the finest). The combined error of a point is the largest magnitude of the
  three (of those that exist).
- the Pareto front: the points no other point beats in both cost and combined error (at most
  as costly and at most as wrong, and better in one), per panel.
- run-to-run scatter: points whose cases differ only in dem.insertion_seed form a group (a
  repeat of a seed counts once); the sample standard deviation of each metric over the group
  is printed and, for the combined error, drawn as a shaded band (mean ± σ) on the chart:
  differences between points within the band are noise.
- self-convergence per axis: the points that change the same keys of points.csv (one axis of
  the grid), with the point named `base`, are compared with the costliest of them (by --cost),
  the finest value of that setting; the differences of z_top, z_int and t_inv are given in D
  and s and in units of the scatter σ of the base's seed group. Two runs that each scatter by
  σ differ by σ√2 (standard deviation): within 2σ (1.4 of that) is within the scatter. Other
  folders beside the points (e.g. a preset run on the same base) are compared with the base.

Writes into SWEEP_DIR (--out to change) pareto.png (combined error against cost, both log
axes, one panel against the experiment and one against the reference point, each point
labelled, the front as a step line with its points filled), pareto-axes.png (one panel per
axis: the differences from its costliest point in seed σ against cost, the ±2σ band shaded;
not drawn without a base point and a seed group), pareto.md (one row per point,
unfinished ones listed as such, then the scatter; also printed) and pareto.csv (the same
numbers, full precision)."""

import argparse
import csv
import math
import os
import re

import numpy as np

from . import common, compare, heights, inversion, scene, style
from .runio import Run, RunError
from .style import plt

METRICS = ("z_top", "z_int", "t_inv")
SEED_KEY = ("dem", "insertion_seed")
COSTS = {"wall": "wall s per simulated s", "core": "core·s per simulated s",
         "cpu": "CPU s per simulated s"}
COST_KEYS = {"wall": "cost", "core": "core_cost", "cpu": "cpu_cost"}
# The paper's simulations reached the experiment within 17 % at worst (Cúñez & Franklin 2020): the bar.
PAPER_WORST = 0.17
# Within this many seed σ a difference is noise (two runs of σ each differ by σ√2; 2σ lets
# about 84 % of pure-noise differences through).
WITHIN_SCATTER = 2.0
BASE_NAME = "base"  # jobs/sweep.py --one-at-a-time names the base point so
# Fewer than two monitor rows give no time span to divide by.
MIN_MONITOR_ROWS = 2
RANKS = re.compile(r"^tubebed \S+: case '.*' on (\d+) ranks?, run folder", re.MULTILINE)
CSV_COLUMNS = (["name", "status", "keys", "ranks", "cost_s_per_s", "core_cost_s_per_s",
                "cpu_cost_s_per_s",
                "z_top_D", "z_int_D", "t_inv_s"] +
               [f"{m}_vs_experiment" for m in METRICS] + ["error_vs_experiment"] +
               [f"{m}_vs_reference" for m in METRICS] + ["error_vs_reference",
                                                         "front_experiment", "front_reference",
                                                         "scatter_group"])


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="SWEEP_DIR",
                        help="folder of a sweep (jobs/sweep.py OUT_DIR: points.csv and a folder "
                             "per point)")
    parser.add_argument("--reference", default=None, metavar="NAME",
                        help="the point the others are compared with (default: the finished "
                             "point with the largest cost)")
    parser.add_argument("--table", default=scene.REFERENCE_TABLE,
                        help="experiment table (CSV: case,U,z_top,z_int[,t_inv],...; default the "
                             "paper's Table 3, as compare)")
    parser.add_argument("--case", default=None,
                        help="the experiment's case of every point (I..IV; default from the bed)")
    parser.add_argument("--cost", choices=sorted(COSTS), default="wall",
                        help="cost along x and for the front: wall, core (wall × ranks) or CPU "
                             "seconds per simulated second (default wall; cpu for a machine "
                             "shared with other jobs)")
    parser.add_argument("--out", default=None, help="output folder (default SWEEP_DIR)")
    parser.add_argument("--flow-start", type=float, default=None, help="as for heights")


# ---------------------------------------------------------------------------- reading

def read_points(sweep_dir):
    """[(name, {case key: value text})] from points.csv in its order, then any other folder
    holding a case.yaml (keys unknown: None)."""
    if not os.path.isdir(sweep_dir):
        raise RunError(f"{sweep_dir}: not a folder")
    points = []
    path = os.path.join(sweep_dir, "points.csv")
    if os.path.exists(path):
        with open(path, encoding="utf-8", newline="") as handle:
            for row in csv.DictReader(handle):
                name = row.pop("name")
                points.append((name, {k: v for k, v in row.items() if v}))
    listed = {name for name, _ in points}
    for name in sorted(os.listdir(sweep_dir)):
        if name not in listed and os.path.exists(os.path.join(sweep_dir, name, "case.yaml")):
            points.append((name, None))
    if not points:
        raise RunError(f"{sweep_dir}: no points (neither points.csv nor a folder with case.yaml; "
                       "write the sweep with jobs/sweep.py first)")
    return points


def wall_and_simulated(monitor, column="wall_time"):
    """(wall seconds, simulated seconds) between the first and the last monitor row (or the
    same of another clock column, cpu_time). A restarted segment's clock starts again at its
    own start (src/app/coupled_run.cpp): where the clock falls, the new segment's first row
    counts with its own value."""
    if monitor is None or column not in monitor or len(monitor["time"]) < MIN_MONITOR_ROWS:
        return math.nan, math.nan
    clock = monitor[column]
    steps = np.diff(clock)
    steps = np.where(steps < 0, clock[1:], steps)
    return float(steps.sum()), float(monitor["time"][-1] - monitor["time"][0])


def rank_counts(log_path):
    """The rank count of each segment that log.txt records, in order."""
    if not os.path.exists(log_path):
        return []
    with open(log_path, encoding="utf-8", errors="replace") as handle:
        return [int(n) for n in RANKS.findall(handle.read())]


def relative(value, expected):
    if not (math.isfinite(value) and math.isfinite(expected)) or expected == 0:
        return math.nan
    return (value - expected) / expected


def combined(differences):
    """The largest magnitude of the relative differences that exist, else NaN."""
    finite = [abs(d) for d in differences if math.isfinite(d)]
    return max(finite) if finite else math.nan


def signature(case):
    """The case without its name and insertion seed: equal for points of one scatter group."""
    def strip(node, path=()):
        if isinstance(node, dict):
            return tuple(sorted((k, strip(v, path + (k,))) for k, v in node.items()
                                if path + (k,) != SEED_KEY and path + (k,) != ("name",)))
        if isinstance(node, list):
            return tuple(strip(v, path) for v in node)
        return node
    return repr(strip(case))


def analyse_point(sweep_dir, name, keys, args, experiment):
    folder = os.path.join(sweep_dir, name)
    point = {"name": name, "keys": keys, "dir": folder, "ranks": math.nan, "cost": math.nan,
             "core_cost": math.nan, "cpu_cost": math.nan, "note": "", "signature": None,
             "group": ""}
    for m in METRICS:
        point[m] = math.nan
    if not os.path.isdir(folder):
        point["status"] = "not written"
        return point
    run = Run(folder)
    point["signature"] = signature(run.case) if run.case else None
    point["seed"] = (run.case or {}).get(SEED_KEY[0], {}).get(SEED_KEY[1])
    if not os.path.exists(os.path.join(folder, "DONE")):
        point["status"] = "unfinished"
        return point
    point["status"] = "finished"
    monitor = run.monitor()
    wall, simulated = wall_and_simulated(monitor)
    point["cost"] = wall / simulated if simulated > 0 else math.nan
    cpu, simulated = wall_and_simulated(monitor, "cpu_time")
    point["cpu_cost"] = cpu / simulated if simulated > 0 else math.nan
    ranks = rank_counts(run.path("log.txt"))
    if ranks:
        point["ranks"] = ranks[-1]
        point["core_cost"] = point["cost"] * ranks[-1]
        if len(set(ranks)) > 1:
            point["note"] = f"segments on {'/'.join(map(str, ranks))} ranks: the last counted"
    try:
        ctx = common.Context(argparse.Namespace(run_dir=folder, out=os.path.join(folder, "post"),
                                                flow_start=args.flow_start, hmf=None))
        inv = inversion.analyse(ctx)
        summary = heights.analyse(ctx, inv["t_inv"])["summary"]
    except RunError as error:
        point["status"] = "finished, unreadable"
        point["note"] = str(error)
        return point
    point.update(z_top=summary["z_top"], z_int=summary["z_int"], t_inv=inv["t_inv"])
    case = args.case or scene.case_name(run.species_counts())
    row = compare.match(experiment, case, run.inlet_velocity()) if case else None
    point["experiment_row"] = (f"case {case}, Ū = {row['U']:g} m/s" if row else
                               f"no experiment row (case {case or '?'}, "
                               f"Ū = {run.inlet_velocity():g} m/s)")
    for m in METRICS:
        expected = row.get(m, math.nan) if row else math.nan
        point[f"{m}_vs_experiment"] = relative(point[m], expected)
    point["error_vs_experiment"] = combined([point[f"{m}_vs_experiment"] for m in METRICS])
    return point


def pareto_front(costs, errors):
    """Indices of the points no other point beats: none at most as costly and at most as wrong
    and better in one. Points without a finite cost or error are not on it."""
    valid = [i for i in range(len(costs)) if math.isfinite(costs[i]) and math.isfinite(errors[i])]
    front = []
    for i in valid:
        beaten = any(costs[j] <= costs[i] and errors[j] <= errors[i] and
                     (costs[j] < costs[i] or errors[j] < errors[i]) for j in valid)
        if not beaten:
            front.append(i)
    return front


def scatter_groups(points):
    """{group label: [point, ...]} of the finished points whose cases differ only in the seed;
    a repeat of a seed already in its group (the same case run again) counts once, the first."""
    by_signature = {}
    for p in points:
        if p["signature"] is not None:
            by_signature.setdefault(p["signature"], []).append(p)
    groups = {}
    for members in by_signature.values():
        finished, seeds = [], set()
        for p in members:
            if p["status"] != "finished":
                continue
            if p.get("seed") in seeds:
                first = next(o for o in finished if o.get("seed") == p.get("seed"))
                p["note"] = (p["note"] + "; " if p["note"] else "") + \
                    f"a repeat of {first['name']} (the same case), not counted in the scatter"
                continue
            seeds.add(p.get("seed"))
            finished.append(p)
        if len(finished) >= 2:
            label = f"seed group {len(groups) + 1}"
            groups[label] = finished
            for p in finished:
                p["group"] = label
    return groups


def sample_std(values):
    # Run-to-run scatter from a handful of seeds: the sample (n − 1) estimate.
    values = [v for v in values if isinstance(v, (int, float)) and math.isfinite(v)]
    return float(np.std(values, ddof=1)) if len(values) >= 2 else math.nan


SCATTER_METRICS = (("cost", "cost (s/s)"), ("core_cost", "core cost"), ("cpu_cost", "CPU cost"),
                   ("z_top", "z_top/D"),
                   ("z_int", "z_int/D"), ("t_inv", "t_inv (s)"),
                   ("error_vs_experiment", "error vs experiment"),
                   ("error_vs_reference", "error vs reference"))


def analyse(args):
    """Every point with its cost, errors and front flags; the reference; the scatter."""
    experiment = scene.read_reference(args.table)
    points = [analyse_point(args.run_dir, name, keys, args, experiment)
              for name, keys in read_points(args.run_dir)]
    finished = [p for p in points if p["status"] == "finished"]
    if not finished:
        raise RunError(f"{args.run_dir}: no finished point (no DONE in any of the "
                       f"{len(points)} point folders): run the sweep first "
                       "(jobs/sweep.py ... --local or --slurm)")
    cost_key = COST_KEYS[args.cost]
    if args.reference is not None:
        reference = next((p for p in finished if p["name"] == args.reference), None)
        if reference is None:
            raise RunError(f"--reference {args.reference}: not a finished point of "
                           f"{args.run_dir} (finished: {', '.join(p['name'] for p in finished)})")
    else:
        # The costliest by the chosen cost where every finished point has it, else by wall time:
        # a point without a CPU clock must not move the reference of every error.
        choose_by = cost_key if all(math.isfinite(p[cost_key]) for p in finished) else "cost"
        costly = [p for p in finished if math.isfinite(p[choose_by])]
        reference = max(costly or finished, key=lambda p: p[choose_by] if costly else 0)
    for p in points:
        for m in METRICS:
            p[f"{m}_vs_reference"] = (relative(p[m], reference[m]) if p["status"] == "finished"
                                      else math.nan)
            p.setdefault(f"{m}_vs_experiment", math.nan)
        p["error_vs_reference"] = combined([p[f"{m}_vs_reference"] for m in METRICS])
        p.setdefault("error_vs_experiment", math.nan)
    costs = [p[cost_key] for p in finished]
    for panel in ("experiment", "reference"):
        front = set(pareto_front(costs, [p[f"error_vs_{panel}"] for p in finished]))
        for i, p in enumerate(finished):
            p[f"front_{panel}"] = i in front
    for p in points:
        p.setdefault("front_experiment", False)
        p.setdefault("front_reference", False)
    groups = scatter_groups(points)
    scatter = {label: {key: sample_std([p[key] for p in members]) for key, _ in SCATTER_METRICS}
               for label, members in groups.items()}
    t_inv_known = any(math.isfinite(p["t_inv_vs_experiment"]) for p in finished)
    result = {"points": points, "finished": finished, "reference": reference, "groups": groups,
              "scatter": scatter, "cost_key": cost_key, "t_inv_known": t_inv_known}
    result.update(axis_comparisons(result))
    return result


def axis_comparisons(result):
    """Each axis's points against its finest (costliest) point, and the folders beside the grid
    against the base, in D, s and units of the base's seed σ."""
    finished, groups = result["finished"], result["groups"]
    base = next((p for p in finished if p["name"] == BASE_NAME and p["keys"] == {}), None)
    if base is None:
        return {"axes": [], "beside": [], "sigma": None, "base": None, "sigma_group": None}
    label = base["group"] or next(iter(groups), None)
    sigma = ({m: result["scatter"][label][m] for m in METRICS} if label else
             {m: math.nan for m in METRICS})
    key = result["cost_key"]
    cost_of = key if all(math.isfinite(p[key]) for p in finished) else "cost"

    def row(p, against, axis):
        out = {"axis": axis, "point": p, "against": against,
               "cost_ratio": p[cost_of] / base[cost_of] if base[cost_of] > 0 else math.nan}
        for m in METRICS:
            out[f"d_{m}"] = p[m] - against[m]
            out[f"sigmas_{m}"] = out[f"d_{m}"] / sigma[m] if sigma[m] > 0 else math.nan
        out["heights_within"] = all(abs(out[f"sigmas_{m}"]) <= WITHIN_SCATTER
                                    for m in ("z_top", "z_int"))
        return out

    by_axis = {}
    for p in finished:
        keys = p["keys"]
        if keys and set(keys) != {".".join(SEED_KEY)}:
            by_axis.setdefault(tuple(keys), []).append(p)
    axes = []
    for keys, members in by_axis.items():
        members = [base] + members
        finest = max(members, key=lambda p: p[cost_of] if math.isfinite(p[cost_of]) else -1)
        axis = ", ".join(keys)
        axes += [row(p, finest, axis) for p in members if p is not finest]
        axes.append(dict(row(finest, finest, axis), finest=True))
    beside = [row(p, base, "(beside the grid)") for p in finished if p["keys"] is None]
    return {"axes": axes, "beside": beside, "sigma": sigma, "base": base, "sigma_group": label}


# ---------------------------------------------------------------------------- output

def percent(value):
    return f"{100 * value:+.1f} %" if math.isfinite(value) else "n/a"


def keys_text(keys):
    if keys is None:
        return "?"
    if not keys:
        return "(base)"
    return "; ".join(f"{k}={v}" for k, v in keys.items())


def markdown(result):
    ref = result["reference"]
    lines = [f"Reference point: {ref['name']}. Errors: relative differences (simulated − "
             "expected)/expected; a point's error is the largest magnitude of its three. "
             "Cost: wall seconds (core: × ranks; CPU: CPU seconds of all ranks) per simulated "
             "second of the flow stage. "
             "Front: on the Pareto front of cost and error (exp.: against the experiment, "
             "ref.: against the reference point).", "",
             "| point | status | keys | ranks | cost | core cost | CPU cost | z_top/D | z_int/D "
             "| t_inv (s) "
             "| Δz_top exp. | Δz_int exp. | Δt_inv exp. | error exp. | Δz_top ref. | "
             "Δz_int ref. | Δt_inv ref. | error ref. | front exp. | front ref. |",
             "|" + "---|" * 20]
    for p in result["points"]:
        cells = [p["name"], p["status"], keys_text(p["keys"]),
                 str(p["ranks"]) if isinstance(p["ranks"], int) else "n/a",
                 common.fmt(p["cost"]), common.fmt(p["core_cost"]), common.fmt(p["cpu_cost"]),
                 common.fmt(p["z_top"]),
                 common.fmt(p["z_int"]), common.fmt(p["t_inv"])]
        cells += [percent(p[f"{m}_vs_experiment"]) for m in METRICS]
        cells += [percent(p["error_vs_experiment"]).lstrip("+")]
        cells += [percent(p[f"{m}_vs_reference"]) for m in METRICS]
        cells += [percent(p["error_vs_reference"]).lstrip("+")]
        cells += ["yes" if p["front_experiment"] else "", "yes" if p["front_reference"] else ""]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    if not result["t_inv_known"]:
        lines += ["", "The experiment table has no t_inv: the errors against the experiment are "
                      "those of z_top and z_int."]
    notes = [f"{p['name']}: {p['note']}" for p in result["points"] if p["note"]]
    if notes:
        lines += ["", "Notes: " + "; ".join(notes) + "."]
    lines += ["", "Run-to-run scatter (points differing only in dem.insertion_seed; sample "
                  "standard deviation):", ""]
    if result["groups"]:
        lines += ["| group | points | " + " | ".join(f"σ {label}" for _, label in SCATTER_METRICS)
                  + " |", "|" + "---|" * (2 + len(SCATTER_METRICS))]
        for label, members in result["groups"].items():
            sigma = result["scatter"][label]
            values = [percent(sigma[k]).lstrip("+") if k.startswith("error") else
                      common.fmt(sigma[k]) for k, _ in SCATTER_METRICS]
            lines.append(f"| {label} | {', '.join(p['name'] for p in members)} | " +
                         " | ".join(values) + " |")
    else:
        lines.append("none (no two finished points differ only in the seed).")
    lines += axis_markdown(result)
    return "\n".join(lines) + "\n"


def axis_markdown(result):
    rows = result["axes"] + result["beside"]
    if not rows:
        return []
    sigma, base = result["sigma"], result["base"]
    lines = ["", "Per axis: each axis's points against its costliest point (marked *; the base is "
             "on every axis): for a numerical setting its finest value, so self-convergence; for "
             "a model choice the model's effect. The folders beside the grid against the "
             f"base. Differences in D (heights) and s (t_inv), and in units of the scatter of "
             f"{result['sigma_group'] or 'no seed group'} (σ z_top = {common.fmt(sigma['z_top'])} "
             f"D, σ z_int = {common.fmt(sigma['z_int'])} D, σ t_inv = "
             f"{common.fmt(sigma['t_inv'])} s); heights within {WITHIN_SCATTER:g}σ are within "
             f"the scatter. Cost: relative to the base's ({common.fmt(base['cost'])} wall, "
             f"{common.fmt(base['cpu_cost'])} CPU s per simulated s).", "",
             "| axis | point | against | cost / base | Δz_top/D | Δz_top/σ | Δz_int/D | Δz_int/σ "
             "| Δt_inv (s) | Δt_inv/σ | heights within the scatter |",
             "|" + "---|" * 11]
    for r in rows:
        p = r["point"]
        finest = r.get("finest", False)
        cells = [r["axis"], p["name"] + (" *" if finest else ""), r["against"]["name"],
                 common.fmt(r["cost_ratio"])]
        for m in METRICS:
            cells += ["" if finest else f"{r[f'd_{m}']:+.3g}",
                      "" if finest else f"{r[f'sigmas_{m}']:+.1f}"]
        cells.append("" if finest else ("yes" if r["heights_within"] else "no"))
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return lines


def write_csv(result, path):
    rows = []
    for p in result["points"]:
        rows.append([p["name"], p["status"], keys_text(p["keys"]),
                     p["ranks"] if isinstance(p["ranks"], int) else "",
                     float(p["cost"]), float(p["core_cost"]), float(p["cpu_cost"]),
                     float(p["z_top"]),
                     float(p["z_int"]), float(p["t_inv"])] +
                    [float(p[f"{m}_vs_experiment"]) for m in METRICS] +
                    [float(p["error_vs_experiment"])] +
                    [float(p[f"{m}_vs_reference"]) for m in METRICS] +
                    [float(p["error_vs_reference"]), int(p["front_experiment"]),
                     int(p["front_reference"]), p["group"]])
    return common.write_csv(path, CSV_COLUMNS, rows)


LABEL_SIZE = 4.5  # pt
LABEL_SHIFTS = [0] + [sign * step for step in range(6, 43, 6) for sign in (1, -1)]  # pt


def label_points(ax, labelled):
    """Each point's name beside it; where it would cover a name already placed (boxes estimated
    from the characters), moved up or down in steps of a line, with a thin leader."""
    ax.get_xlim(), ax.get_ylim()  # settle the autoscaled limits the transform uses
    to_points = 72.0 / ax.figure.dpi
    placed = []
    height, width_per_char = 1.25 * LABEL_SIZE, 0.55 * LABEL_SIZE
    for name, x, y in sorted(labelled, key=lambda item: (item[2], item[1])):
        px, py = (to_points * v for v in ax.transData.transform((x, y)))
        width = width_per_char * len(name)
        for shift in LABEL_SHIFTS:
            box = (px + 3, py + 2 + shift, px + 3 + width, py + 2 + shift + height)
            if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                       for b in placed):
                break
        placed.append(box)
        ax.annotate(name, (x, y), xytext=(3, 2 + shift), textcoords="offset points",
                    fontsize=LABEL_SIZE, color="0.25",
                    arrowprops=dict(arrowstyle="-", lw=0.3, color="0.6", shrinkA=0, shrinkB=2)
                    if abs(shift) > 0 else None)


def draw_panel(ax, result, panel):
    finished, key = result["finished"], result["cost_key"]
    error_key = f"error_vs_{panel}"
    shown = [p for p in finished if math.isfinite(p[key]) and math.isfinite(p[error_key])
             and p[error_key] > 0]  # a log axis: the reference against itself (0) is not shown
    for p in shown:
        on_front = p[f"front_{panel}"]
        ax.plot(p[key], p[error_key], "o", ms=4, color="k", mfc="k" if on_front else "none",
                mew=0.7, zorder=3)
    front = sorted((p for p in finished if p[f"front_{panel}"]), key=lambda p: p[key])
    if front:
        xs = [p[key] for p in front if p[error_key] > 0]
        ys = [p[error_key] for p in front if p[error_key] > 0]
        exact = [p for p in front if p[error_key] <= 0]
        if exact and xs:  # the front ends at a point without error: run on to its cost
            xs.append(exact[0][key])
            ys.append(ys[-1])
        if xs:
            ax.plot(xs, ys, drawstyle="steps-post", color="#D55E00", lw=0.9, zorder=2,
                    label="Pareto front")
    for n, (label, members) in enumerate(result["groups"].items()):
        values = [p[error_key] for p in members if math.isfinite(p[error_key])]
        sigma = sample_std(values)
        if math.isfinite(sigma) and values:
            mean = float(np.mean(values))
            low = mean - sigma if mean - sigma > 0 else mean / 10  # keep the band on a log axis
            ax.axhspan(low, mean + sigma, color="#0072B2", alpha=0.12, lw=0, zorder=0,
                       label=f"run-to-run scatter ({label}, ±σ)" if n == 0 else None)
    if panel == "experiment":
        ax.axhline(PAPER_WORST, color="0.5", ls="--", lw=0.6, label="17 % (the paper's worst)")
        ax.set_ylabel("largest relative error vs the experiment")
    else:
        ref = result["reference"]
        if math.isfinite(ref[key]):
            ax.axvline(ref[key], color="0.5", ls=":", lw=0.6, label=f"reference: {ref['name']}")
        ax.set_ylabel("largest relative difference vs the reference")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"cost ({COSTS[next(c for c, k in COST_KEYS.items() if k == key)]})")
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="best", fontsize=5.5)
    label_points(ax, [(p["name"], p[key], p[error_key]) for p in shown])
    if not shown:
        ax.text(0.5, 0.5, "no finished point with a cost and an error", transform=ax.transAxes,
                ha="center", va="center", fontsize=7, color="0.4")


def figure(result, out):
    fig, axes = plt.subplots(1, 2, figsize=(style.DOUBLE_COLUMN, 3.2))
    draw_panel(axes[0], result, "experiment")
    draw_panel(axes[1], result, "reference")
    fig.tight_layout()
    return style.save(fig, out, "pareto")


METRIC_STYLE = {"z_top": ("o", "#D55E00", "z_top"), "z_int": ("s", "#0072B2", "z_int"),
                "t_inv": ("^", "0.4", "t_inv")}


def value_text(name):
    """A point's value from its folder name (jobs/sweep.py: key=value), short enough for a tick."""
    value = name.split("=", 1)[-1]
    try:
        return f"{float(value):.3g}"
    except ValueError:
        return value.replace("_radial_cells-", "/")[:24]


def axes_figure(result, out):
    """One panel per axis of the grid: each point's differences from the axis's costliest point
    in seed σ against its cost, with the band of ±WITHIN_SCATTER σ; None without axes or σ."""
    axes = {}
    for r in result["axes"]:
        axes.setdefault(r["axis"], []).append(r)
    sigma = result["sigma"]
    if not axes or not all(math.isfinite(sigma[m]) and sigma[m] > 0 for m in METRICS):
        return None
    key = result["cost_key"]
    columns = min(3, len(axes))
    rows = math.ceil(len(axes) / columns)
    fig, panels = plt.subplots(rows, columns, figsize=(style.DOUBLE_COLUMN, 2.1 * rows),
                               squeeze=False)
    for panel, (axis, members) in zip(panels.flat, axes.items()):
        # Cheapest first, one place a point; each labelled with its cost.
        members = sorted(members, key=lambda r: r["point"][key])
        places = range(len(members))
        panel.axhspan(-WITHIN_SCATTER, WITHIN_SCATTER, color="#0072B2", alpha=0.12, lw=0,
                      zorder=0)
        panel.axhline(0, color="0.6", lw=0.5, zorder=1)
        for m in METRICS:
            marker, colour, label = METRIC_STYLE[m]
            panel.plot(places, [0 if r.get("finest") else r[f"sigmas_{m}"] for r in members],
                       marker=marker, color=colour, ms=3.5, lw=0.7, label=label, zorder=3)
        panel.set_xticks(list(places))
        panel.set_xticklabels(
            [f"{value_text(r['point']['name'])}{' *' if r.get('finest') else ''}\n"
             f"{common.fmt(r['point'][key])}" for r in members], fontsize=4.5)
        panel.set_xlim(-0.5, len(members) - 0.5)
        panel.set_title(axis if len(axis) < 48 else axis[:45] + "…", fontsize=6)
        panel.set_ylabel("difference from * (seed σ)", fontsize=5.5)
        panel.tick_params(axis="y", labelsize=5)
    for panel in panels[-1]:
        panel.set_xlabel(f"value, and its cost "
                         f"({COSTS[next(c for c, k in COST_KEYS.items() if k == key)]})",
                         fontsize=5.5)
    for panel in list(panels.flat)[len(axes):]:
        panel.set_visible(False)
    panels.flat[0].legend(loc="best", fontsize=5)
    fig.tight_layout()
    return style.save(fig, out, "pareto-axes")


def main(args):
    result = analyse(args)
    out = args.out or args.run_dir
    os.makedirs(out, exist_ok=True)
    table = markdown(result)
    with open(os.path.join(out, "pareto.md"), "w", encoding="utf-8") as handle:
        handle.write(table)
    csv_path = write_csv(result, os.path.join(out, "pareto.csv"))
    png = figure(result, out)
    axes_png = axes_figure(result, out)
    print(table)
    points, finished = result["points"], result["finished"]
    unfinished = [p["name"] for p in points if p["status"] != "finished"]
    lines = [f"{len(points)} points, {len(finished)} finished"
             + (f"; not finished: {', '.join(unfinished)}" if unfinished else ""),
             f"reference point: {result['reference']['name']}"]
    for panel in ("experiment", "reference"):
        lines.append(f"front against the {panel}: " + ", ".join(
            p["name"] for p in sorted(finished, key=lambda p: p[result["cost_key"]])
            if p[f"front_{panel}"]))
    rows = {p.get("experiment_row") for p in finished if p.get("experiment_row")}
    lines.append("experiment: " + "; ".join(sorted(rows)))
    for label, members in result["groups"].items():
        sigma = result["scatter"][label]
        lines.append(f"run-to-run scatter ({label}: {', '.join(p['name'] for p in members)}): " +
                     ", ".join(f"σ {name} = {common.fmt(sigma[k])}"
                               for k, name in SCATTER_METRICS))
    lines += [f"table {os.path.join(out, 'pareto.md')}", f"table {csv_path}", f"figure {png}"]
    if axes_png:
        lines.append(f"figure {axes_png}")
    common.print_summary("pareto", lines)
    return {"figures": [png] + ([axes_png] if axes_png else []), "tables": [csv_path],
            "markdown": table, "result": result}
