"""stability: the map of a stability study (tests/stability/stability.py run DIR) from
DIR/results.csv. Per series, one panel: the swept parameter along x (log scale where it spans
more than a decade), one row per method, each point marked by its outcome — stable (a disc
coloured by its relative error against the converged value), detected (a run stopped by a
guard: a cross, the guard named in the table) or silent (status 0 with an impossible result:
a red square). Writes DIR/stability.png (or --out) and DIR/stability.md, the table of every
point, which it also prints."""

import csv
import math
import os

import numpy as np

from . import common, style
from .runio import RunError
from .style import plt

COLUMNS = ("series", "method", "parameter", "value", "outcome", "guard", "error",
           "wall_seconds", "detail")
OUTCOMES = ("stable", "detected", "silent")
# Error colour scale: below 0.1 % a point is as good as converged, above 100 % it is wrong.
ERROR_RANGE = (1e-3, 1.0)
# The map is a page of markers and labels, legible at half the journal resolution and kept
# small enough to commit next to the report.
MAP_DPI = 150
# Series in the order of the suite; others after them, in the order they appear.
SERIES_ORDER = ("dem_step", "fluid_courant", "void_fraction", "coupling")


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="DIR",
                        help="folder of a stability study (holding results.csv)")
    parser.add_argument("--out", help="output folder (default DIR)")


def read_results(path):
    """The rows of results.csv, value and error as floats (error NaN where empty)."""
    if not os.path.exists(path):
        raise RunError(f"{path}: no such file (run tests/stability/stability.py run first)")
    rows = []
    with open(path, encoding="utf-8", newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or ())]
        if missing:
            raise RunError(f"{path}: missing column(s) {', '.join(missing)}")
        for row in reader:
            if row["outcome"] not in OUTCOMES:
                raise RunError(f"{path}: unknown outcome {row['outcome']!r}")
            row["value"] = float(row["value"])
            row["error"] = float(row["error"]) if row["error"] else math.nan
            rows.append(row)
    if not rows:
        raise RunError(f"{path}: no results")
    return rows


def series_order(rows):
    """Series and, per series, methods in the order they first appear."""
    order = {}
    for row in rows:
        methods = order.setdefault(row["series"], [])
        if row["method"] not in methods:
            methods.append(row["method"])
    rank = {name: i for i, name in enumerate(SERIES_ORDER)}
    names = sorted(order, key=lambda n: (rank.get(n, len(rank)), list(order).index(n)))
    return {name: order[name] for name in names}


def draw(rows, out_dir):
    order = series_order(rows)
    heights = [0.8 + 0.2 * len(methods) for methods in order.values()]
    fig, axes = plt.subplots(len(order), 1, squeeze=False, layout="constrained",
                             figsize=(style.DOUBLE_COLUMN, sum(heights) + 0.4),
                             gridspec_kw={"height_ratios": heights})
    norm = plt.matplotlib.colors.LogNorm(*ERROR_RANGE)
    cmap = plt.get_cmap("viridis")
    for ax, (series, methods) in zip(axes[:, 0], order.items()):
        mine = [r for r in rows if r["series"] == series]
        y = {m: i for i, m in enumerate(methods)}
        stable = [r for r in mine if r["outcome"] == "stable"]
        errors = np.array([r["error"] if math.isfinite(r["error"]) else ERROR_RANGE[0]
                           for r in stable])
        ax.scatter([r["value"] for r in stable], [y[r["method"]] for r in stable],
                   c=np.clip(errors, *ERROR_RANGE), cmap=cmap, norm=norm, s=30,
                   edgecolors="k", linewidths=0.3, label="stable (colour: error)", zorder=3)
        for outcome, marker, colour in (("detected", "x", "0.2"), ("silent", "s", "#D00000")):
            pick = [r for r in mine if r["outcome"] == outcome]
            ax.scatter([r["value"] for r in pick], [y[r["method"]] for r in pick],
                       marker=marker, s=34, color=colour, linewidths=1.2, label=outcome,
                       zorder=3)
        values = [r["value"] for r in mine if r["value"] > 0]
        if values and max(values) / min(values) > 10:
            ax.set_xscale("log")
        ax.set_yticks(range(len(methods)))
        ax.set_yticklabels(methods, fontsize=6)
        ax.set_ylim(len(methods) - 0.5, -0.5)
        ax.set_xlabel(mine[0]["parameter"])
        ax.set_title(series, loc="left")
        ax.grid(axis="x", color="0.9", lw=0.5)
    axes[0, 0].legend(loc="lower right", bbox_to_anchor=(1, 1.0), ncol=3, fontsize=6)
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes[:, 0].tolist(),
                 label="relative error (stable points)", fraction=0.03, pad=0.01)
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "stability.png")
    fig.savefig(path, dpi=MAP_DPI)
    plt.close(fig)
    return path


def markdown_table(rows):
    lines = ["| series | method | parameter | value | outcome | guard | error | wall (s) | detail |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        error = f"{100 * r['error']:.2f} %" if math.isfinite(r["error"]) else ""
        detail = r["detail"].replace("|", "/")
        lines.append(f"| {r['series']} | {r['method']} | {r['parameter']} | {r['value']:g} | "
                     f"{r['outcome']} | {r['guard']} | {error} | {r['wall_seconds']} | "
                     f"{detail} |")
    return "\n".join(lines) + "\n"


def main(args):
    rows = read_results(os.path.join(args.run_dir, "results.csv"))
    out = args.out or args.run_dir
    os.makedirs(out, exist_ok=True)
    png = draw(rows, out)
    markdown = markdown_table(rows)
    table = os.path.join(out, "stability.md")
    with open(table, "w", encoding="utf-8") as handle:
        handle.write(markdown)
    print(markdown, end="")
    counts = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
    common.print_summary("stability", [
        f"{len(rows)} points: " + ", ".join(f"{counts[o]} {o}" for o in OUTCOMES),
        f"table {table}", f"figure {png}"])
    return {"figures": [png], "tables": [table], "markdown": markdown, "counts": counts}
