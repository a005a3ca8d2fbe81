"""compare: the bed heights of a set of runs against a reference table (by default the
experiment of Cúñez & Franklin 2020, Table 3: postproc/reference/cunez2020_table3.csv), with
relative differences. A run is matched to the reference row of its bed (the paper's cases
I–IV by species counts, or --case) and superficial velocity (nearest, within 2 %)."""

import argparse
import math
import os


from . import common, heights, scene, style
from .style import plt

QUANTITIES = ("z_top_ini", "z_int_ini", "z_top", "z_int", "sigma_ztop", "sigma_zint")
LABELS = {"z_top_ini": r"$z_{top,ini}/D$", "z_int_ini": r"$z_{int,ini}/D$",
          "z_top": r"$z_{top}/D$", "z_int": r"$z_{int}/D$", "sigma_ztop": r"$\sigma_{ztop}/D$",
          "sigma_zint": r"$\sigma_{zint}/D$"}


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="RUN_DIR", nargs="+", help="run folders")
    parser.add_argument("--reference", default=scene.REFERENCE_TABLE,
                        help="reference table (CSV: case,U," + ",".join(QUANTITIES) + ")")
    parser.add_argument("--case", default=None, help="reference case of every run (I..IV)")
    parser.add_argument("--out", default=None, help="output folder (default FIRST_RUN/post)")
    parser.add_argument("--flow-start", type=float, default=None, help="as for heights")
    common.add_earlier_argument(parser)


def match(reference, case, velocity):
    rows = [r for r in reference if r["case"] == case]
    if not rows or not math.isfinite(velocity):
        return None
    best = min(rows, key=lambda r: abs(r["U"] - velocity))
    return best if abs(best["U"] - velocity) <= 0.02 * best["U"] else None


def headline(table, t_inv):
    """The goals' figures: the mean and the largest relative difference of the heights after the
    inversion (z_top, z_int) and at rest, over the runs with a reference; and t_inv of every run
    X against X-novm, the same run without virtual mass."""
    lines = []
    for label, quantities, goal in (("after the inversion (z_top, z_int)", ("z_top", "z_int"),
                                     "goal: each within 10 %, their mean within 5 %"),
                                    ("at rest (z_top,ini, z_int,ini)", ("z_top_ini", "z_int_ini"),
                                     "goal: within 5 %")):
        rows = [r for r in table if r["quantity"] in quantities
                and math.isfinite(r["relative_difference"])]
        if not rows:
            continue
        mean = sum(r["relative_difference"] for r in rows) / len(rows)
        worst = max(rows, key=lambda r: abs(r["relative_difference"]))
        runs = len({r["run"] for r in rows})
        lines.append(f"- Heights {label}, {runs} run(s): mean difference {100 * mean:+.1f} %, "
                     f"largest {100 * worst['relative_difference']:+.1f} % "
                     f"({worst['run']} {worst['quantity']}); {goal}.")
    for name, with_vm in sorted(t_inv.items()):
        without = t_inv.get(name + "-novm")
        if without is None or not (math.isfinite(with_vm) and math.isfinite(without)):
            continue
        change = with_vm - without
        lines.append(f"- Virtual mass: t_inv of {name} {with_vm:.2f} s with it, {without:.2f} s "
                     f"without ({name}-novm): {change:+.2f} s ({100 * change / without:+.1f} %).")
    return "\n".join(lines) + "\n" if lines else "- No run with a reference.\n"

def main(args):
    reference = scene.read_reference(args.reference)
    out = args.out or os.path.join(args.run_dir[0], "post")
    os.makedirs(out, exist_ok=True)
    table, t_inv = [], {}
    for run_dir in args.run_dir:
        ctx = common.Context(argparse.Namespace(run_dir=run_dir, out=os.path.join(run_dir, "post"),
                                                flow_start=args.flow_start, hmf=None))
        case = args.case or scene.case_name(ctx.run.species_counts())
        velocity = ctx.run.inlet_velocity()
        summary = heights.analyse(ctx)["summary"]
        t_inv[ctx.run.name] = summary["t_inv"]
        ref = match(reference, case, velocity) if case else None
        for q in QUANTITIES:
            value = summary[q]
            expected = ref[q] if ref else math.nan
            relative = (value - expected) / expected if ref and expected else math.nan
            table.append({"run": ctx.run.name, "dir": run_dir, "case": case or "?", "U": velocity,
                          "quantity": q, "simulated": value, "reference": expected,
                          "relative_difference": relative})
    # Earlier runs: their rows as they were written, and t_inv from table.csv beside them.
    present = {r["run"] for r in table}
    earlier = common.earlier_rows(getattr(args, "earlier", None), "compare.csv", present)
    if earlier:
        table = sorted(table + [{"run": r["run"], "dir": None, "case": r["case"], "U": r["U_m_s"],
                                 "quantity": r["quantity"], "simulated": r["simulated"],
                                 "reference": r["reference"],
                                 "relative_difference": r["relative_difference"]}
                                for r in earlier], key=lambda r: r["run"])
        for r in common.earlier_rows(getattr(args, "earlier", None), "table.csv", present):
            t_inv[r["run"]] = r["t_inv"]
    common.write_csv(os.path.join(out, "compare.csv"),
                     ["run", "case", "U_m_s", "quantity", "simulated", "reference",
                      "relative_difference"],
                     [(r["run"], r["case"], r["U"], r["quantity"], r["simulated"], r["reference"],
                       r["relative_difference"]) for r in table])
    lines = ["| run | case | Ū (m/s) | quantity | tubebed | reference | difference |",
             "|---|---|---|---|---|---|---|"]
    for r in table:
        diff = (f"{100 * r['relative_difference']:+.1f} %"
                if math.isfinite(r["relative_difference"]) else "n/a")
        lines.append(f"| {r['run']} | {r['case']} | {r['U']:g} | {r['quantity']} | "
                     f"{common.fmt(r['simulated'])} | {common.fmt(r['reference'])} | {diff} |")
    markdown = "\n".join(lines) + "\n"
    with open(os.path.join(out, "compare.md"), "w", encoding="utf-8") as handle:
        handle.write(markdown)
    with open(os.path.join(out, "headline.md"), "w", encoding="utf-8") as handle:
        handle.write(headline(table, t_inv))

    fig, ax = plt.subplots(figsize=(style.SINGLE_COLUMN, style.SINGLE_COLUMN * 0.9))
    markers = dict(zip(QUANTITIES, "o^sDvP"))
    finite = [r for r in table if math.isfinite(r["simulated"]) and math.isfinite(r["reference"])]
    top = max([max(r["simulated"], r["reference"]) for r in finite] + [1.0]) * 1.1
    ax.plot([0, top], [0, top], color="0.5", lw=0.6)
    ax.fill_between([0, top], [0, 0.83 * top], [0, 1.17 * top], color="0.92", lw=0,
                    label="±17 % (the paper's worst)")
    for q in QUANTITIES:
        rows = [r for r in finite if r["quantity"] == q]
        if rows:
            ax.plot([r["reference"] for r in rows], [r["simulated"] for r in rows], markers[q],
                    ms=4, mfc="none", label=LABELS[q])
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("experiment")
    ax.set_ylabel("tubebed")
    ax.set_aspect("equal")
    ax.legend(loc="upper left", fontsize=6)
    fig.tight_layout()
    png = style.save(fig, out, "compare")
    worst = max((abs(r["relative_difference"]) for r in finite if r["quantity"] in
                 ("z_top_ini", "z_int_ini", "z_top", "z_int")), default=math.nan)
    common.print_summary("compare", [
        f"{len({r['run'] for r in table})} run(s) against {os.path.basename(args.reference)}; "
        f"largest relative difference of a mean height: "
        f"{'n/a' if not math.isfinite(worst) else f'{100 * worst:.1f} %'}",
        f"table {os.path.join(out, 'compare.md')}", f"figure {png}"])
    return {"figures": [png], "tables": [os.path.join(out, "compare.csv")], "markdown": markdown,
            "table": table}
