"""table: one row per run with everything the paper tabulates for it: the heights at rest and
after the inversion (heights), the distances travelled per species over h_mf and their ratio
(distances), t_inv and A (inversion), and the run's cost (wall time between its first and last
monitor rows, restarts counted once; ranks of its last segment, from log.txt)."""

import argparse
import math
import os

from . import common, distances, heights, inversion, pareto
from .runio import RunError

COLUMNS = (
    ("z_top_ini", "z_top,ini/D"), ("z_int_ini", "z_int,ini/D"), ("z_top", "z_top/D"),
    ("z_int", "z_int/D"), ("sigma_ztop", "σ_ztop/D"), ("sigma_zint", "σ_zint/D"),
    ("delta1", "Δ1/h_mf"), ("sigma1", "σ1/h_mf"), ("delta2", "Δ2/h_mf"), ("sigma2", "σ2/h_mf"),
    ("delta_ratio", "Δ2/Δ1"), ("t_inv", "t_inv (s)"), ("A", "A"), ("wall_hours", "wall (h)"),
    ("ranks", "ranks"),
)


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="RUN_DIR", nargs="+", help="run folders")
    parser.add_argument("--out", default=None, help="output folder (default FIRST_RUN/post)")
    parser.add_argument("--flow-start", type=float, default=None, help="as for heights")
    common.add_earlier_argument(parser)


def row_of(run_dir, flow_start=None):
    ctx = common.Context(argparse.Namespace(run_dir=run_dir, out=os.path.join(run_dir, "post"),
                                            flow_start=flow_start, hmf=None))
    row = {"run": os.path.basename(os.path.normpath(run_dir))}
    inv = inversion.analyse(ctx)
    summary = heights.analyse(ctx, inv["t_inv"])["summary"]
    row.update({k: v for k, v in summary.items() if k in dict(COLUMNS)})
    row["t_inv"], row["A"], row["status"] = inv["t_inv"], inv["A"], inv["status"]
    held = summary["beads_at_top"]
    if math.isfinite(held) and held >= 1:
        row["status"] += (f"; {held:.0f} beads against the tube's top in the averaging window"
                          + (": the bed reached the outlet, z_top is the tube's"
                             if summary["top_is_tube"] else ""))
    travelled = distances.analyse(ctx)
    for kind in (1, 2):
        stats = travelled["per_species"].get(kind)
        row[f"delta{kind}"] = stats["mean_hmf"] if stats else math.nan
        row[f"sigma{kind}"] = stats["std_hmf"] if stats else math.nan
    row["delta_ratio"] = travelled["ratio"]
    wall, _ = pareto.wall_and_simulated(ctx.run.monitor())
    row["wall_hours"] = wall / 3600
    ranks = pareto.rank_counts(ctx.run.path("log.txt"))
    row["ranks"] = ranks[-1] if ranks else math.nan
    return row


def main(args):
    out = args.out or os.path.join(args.run_dir[0], "post")
    os.makedirs(out, exist_ok=True)
    rows = []
    for run_dir in args.run_dir:
        try:
            rows.append(row_of(run_dir, args.flow_start))
        except RunError as error:
            rows.append({"run": os.path.basename(os.path.normpath(run_dir)),
                         "status": f"unreadable: {error}"})
    earlier = common.earlier_rows(getattr(args, "earlier", None), "table.csv", {r["run"] for r in rows})
    if earlier:
        rows = sorted(rows + earlier, key=lambda r: r["run"])
    keys = [k for k, _ in COLUMNS]
    common.write_csv(os.path.join(out, "table.csv"), ["run"] + keys + ["status"],
                     [[r["run"]] + [r.get(k, math.nan) for k in keys] + [r.get("status", "")]
                      for r in rows])
    lines = ["| run | " + " | ".join(label for _, label in COLUMNS) + " | inversion |",
             "|---" * (len(COLUMNS) + 2) + "|"]
    for r in rows:
        cells = [common.fmt(r.get(k, math.nan)) if k != "ranks" else
                 (str(int(r["ranks"])) if math.isfinite(r.get("ranks", math.nan)) else "n/a")
                 for k in keys]
        lines.append(f"| {r['run']} | " + " | ".join(cells) + f" | {r.get('status', '')} |")
    markdown = "\n".join(lines) + "\n"
    with open(os.path.join(out, "table.md"), "w", encoding="utf-8") as handle:
        handle.write(markdown)
    common.print_summary("table", [f"{len(rows)} run(s)", f"table {os.path.join(out, 'table.md')}"])
    return {"rows": rows, "markdown": markdown, "tables": [os.path.join(out, "table.csv")]}
