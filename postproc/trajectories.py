"""trajectories: the paths of chosen particles (--ids) or, by default, of a typical particle of
each species (the one whose distance travelled is nearest its species' median), as height H/D
against the lateral position x/R, start and end marked, from the flow start to the end of the
inversion (as distances)."""

import numpy as np

from . import common, distances, style
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser)
    parser.add_argument("--ids", default=None, help="comma-separated particle ids")
    parser.add_argument("--until", type=float, default=None,
                        help="end of the path after the flow start, s (default: t_inv)")


def typical_ids(particles, lengths):
    chosen = []
    for kind in sorted(set(int(k) for k in particles.species)):
        rows = np.flatnonzero((particles.species == kind) & np.isfinite(lengths))
        if rows.size:
            median = np.median(lengths[rows])
            chosen.append(int(particles.ids[rows[np.argmin(np.abs(lengths[rows] - median))]]))
    return chosen


def main(args):
    ctx = common.Context(args)
    particles = ctx.particles()
    result = distances.analyse(ctx, args.until)
    ids = ([int(i) for i in args.ids.split(",")] if args.ids
           else typical_ids(particles, result["lengths"]))
    inside = (particles.times >= result["start"] - 1e-12) & (particles.times <= result["end"] + 1e-12)
    radius_tube = ctx.diameter / 2
    fig, axes = plt.subplots(1, len(ids), figsize=(min(style.DOUBLE_COLUMN, 1.6 * len(ids) + 0.6),
                                                   3.2), sharey=True, squeeze=False)
    rows_out = []
    top = 0.0
    for ax, pid in zip(axes[0], ids):
        row = int(np.searchsorted(particles.ids, pid))
        if row >= len(particles.ids) or particles.ids[row] != pid:
            raise SystemExit(f"trajectories: no particle with id {pid}")
        kind = int(particles.species[row])
        path = particles.position[inside, row, :]
        x, h = path[:, 0] / radius_tube, path[:, 2] / ctx.diameter
        top = max(top, float(np.nanmax(h)))
        ax.plot(x, h, color=style.colour(kind), lw=0.7)
        ax.plot(x[0], h[0], "o", ms=4, mfc="white", mec="k", mew=0.8, label="start")
        ax.plot(x[-1], h[-1], "s", ms=4, color="k", label="end")
        ax.axvline(-1, color="0.3", lw=1.2)
        ax.axvline(1, color="0.3", lw=1.2)
        ax.set_xlim(-1.08, 1.08)
        ax.set_xlabel("$x/R$")
        ax.set_title(f"id {pid}, species {kind}")
        for t, p in zip(particles.times[inside], path):
            rows_out.append((pid, kind, float(t), *p.tolist()))
    for ax in axes[0]:
        ax.set_ylim(0, top * 1.05 + 0.1)
    axes[0][0].set_ylabel("$H/D$")
    axes[0][0].legend(loc="lower left", fontsize=6)
    fig.tight_layout()
    png = style.save(fig, ctx.out, "trajectories")
    common.write_csv(ctx.path("trajectories.csv"), ["id", "species", "time_s", "x_m", "y_m", "z_m"],
                     rows_out)
    common.print_summary("trajectories", [
        f"particles {', '.join(str(i) for i in ids)} from t = {result['start']:g} s to "
        f"{result['end']:.4g} s ({result['source']})", f"figure {png}"])
    return {"figures": [png], "tables": [ctx.path("trajectories.csv")]}
