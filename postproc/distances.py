"""distances: the total distance travelled by each particle between the flow start and the
end of the inversion (t_inv; or --until), as the sum of the straight steps between consecutive
snapshots (so motion faster than the snapshot interval is not counted); the mean Δ and the
standard deviation σ per species over h_mf, and Δ2/Δ1."""

import math

import numpy as np

from . import common, inversion, style
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser)
    parser.add_argument("--until", type=float, default=None,
                        help="end of the path after the flow start, s (default: t_inv)")


def window(ctx, until=None):
    """(start, end) absolute times of the paths, and what fixed the end."""
    if until is not None:
        return ctx.flow_start, ctx.flow_start + until, "--until"
    t_inv = inversion.analyse(ctx)["t_inv"]
    if math.isfinite(t_inv):
        return ctx.flow_start, ctx.flow_start + t_inv, "t_inv"
    return ctx.flow_start, float(ctx.particles().times[-1]), "the end of the run (no t_inv)"


def path_lengths(particles, start, end):
    """Per particle: length of the polyline through its positions at the snapshots within
    [start, end], m (NaN for a particle missing from any of them)."""
    inside = (particles.times >= start - 1e-12) & (particles.times <= end + 1e-12)
    positions = particles.position[inside]
    if len(positions) < 2:
        return np.zeros(len(particles.ids))
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=2)
    return steps.sum(axis=0)


def analyse(ctx, until=None):
    particles = ctx.particles()
    start, end, source = window(ctx, until)
    lengths = path_lengths(particles, start, end)
    hmf, hmf_source = ctx.hmf()
    per_species = {}
    for kind in sorted(set(int(k) for k in particles.species)):
        values = lengths[(particles.species == kind) & np.isfinite(lengths)]
        per_species[kind] = {"count": int(values.size), "mean": float(values.mean()),
                             "std": float(values.std()), "mean_hmf": float(values.mean()) / hmf,
                             "std_hmf": float(values.std()) / hmf}
    ratio = (per_species[2]["mean"] / per_species[1]["mean"]
             if 1 in per_species and 2 in per_species and per_species[1]["mean"] > 0 else math.nan)
    return {"lengths": lengths, "per_species": per_species, "ratio": ratio, "start": start,
            "end": end, "source": source, "hmf": hmf, "hmf_source": hmf_source}


def figure(ctx, result):
    particles = ctx.particles()
    fig, ax = plt.subplots(figsize=(style.SINGLE_COLUMN, 2.4))
    values = result["lengths"] / result["hmf"]
    finite = values[np.isfinite(values)]
    bins = np.linspace(0, max(float(finite.max()), 1e-9) * 1.05, 25) if finite.size else 10
    for kind, stats in result["per_species"].items():
        ax.hist(values[particles.species == kind], bins=bins, color=style.colour(kind), alpha=0.55,
                label=f"{ctx.run.species_name(kind)}: Δ/h_mf = {stats['mean_hmf']:.3g}")
        ax.axvline(stats["mean_hmf"], color=style.colour(kind), lw=1.0)
    ax.set_xlabel(r"distance travelled / $h_{mf}$")
    ax.set_ylabel("particles")
    ax.legend(loc="upper right")
    fig.tight_layout()
    return style.save(fig, ctx.out, "distances")


def main(args):
    ctx = common.Context(args)
    result = analyse(ctx, args.until)
    particles = ctx.particles()
    common.write_csv(ctx.path("distances.csv"), ["id", "species", "distance_m", "distance_hmf"],
                     zip(particles.ids.tolist(), particles.species.tolist(),
                         result["lengths"].tolist(), (result["lengths"] / result["hmf"]).tolist()))
    rows = [(k, s["count"], s["mean"], s["std"], s["mean_hmf"], s["std_hmf"])
            for k, s in result["per_species"].items()]
    common.write_csv(ctx.path("distances_summary.csv"),
                     ["species", "particles", "mean_m", "std_m", "mean_hmf", "std_hmf"], rows)
    png = figure(ctx, result)
    lines = [f"paths from t = {result['start']:g} s to {result['end']:.4g} s ({result['source']}); "
             f"h_mf = {result['hmf']:g} m from {result['hmf_source']}"]
    for kind, s in result["per_species"].items():
        lines.append(f"{ctx.run.species_name(kind)}: Δ/h_mf = {s['mean_hmf']:.3f}, "
                     f"σ/h_mf = {s['std_hmf']:.3f} ({s['count']} particles)")
    lines.append(f"Δ2/Δ1 = {common.fmt(result['ratio'], 4)}")
    lines.append(f"figure {png}")
    common.print_summary("distances", lines)
    return {"result": result, "figures": [png], "tables": [ctx.path("distances_summary.csv")]}
