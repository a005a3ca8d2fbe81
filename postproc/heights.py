"""heights: z_top(t)/D and z_int(t)/D (definitions in bedheights.py and postproc/README.md),
their values at rest before the flow starts and their time mean and standard deviation after
the inversion (from t_inv of the inversion subcommand to the end of the run)."""

import math

import numpy as np

from . import bedheights, common, inversion, style
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser)
    parser.add_argument("--after", type=float, default=None,
                        help="start of the averaging window after the flow start, s "
                             "(default: t_inv)")


def series(ctx):
    """(times, z_top, z_int), m, of every particle snapshot."""
    cached = getattr(ctx, "_height_series", None)
    if cached is not None:
        return cached
    particles = ctx.particles()
    top = np.empty(len(particles))
    interface = np.empty(len(particles))
    for t in range(len(particles)):
        z = particles.position[t, :, 2]
        present = np.isfinite(z)
        top[t], interface[t] = bedheights.bed_heights(z[present], particles.radius[present],
                                                      particles.species[present])
    ctx._height_series = (particles.times, top, interface)
    return ctx._height_series


def at_rest(ctx):
    times, top, interface = series(ctx)
    before = np.flatnonzero(times <= ctx.flow_start + 1e-12)
    i = int(before[-1]) if before.size else 0
    return {"time": float(times[i]), "z_top": float(top[i]), "z_int": float(interface[i])}


def analyse(ctx, after=None):
    times, top, interface = series(ctx)
    rest = at_rest(ctx)
    if after is None:
        inv = inversion.analyse(ctx)
        after, source = inv["t_inv"], "t_inv"
    else:
        source = "--after"
    window = (times >= ctx.flow_start + after - 1e-12) if math.isfinite(after) else \
        np.zeros(times.shape, dtype=bool)
    d = ctx.diameter

    def stats(values):
        v = values[window & np.isfinite(values)]
        return (float(v.mean()), float(v.std())) if v.size else (math.nan, math.nan)

    # Beads touching the tube's top (their top within 1 % of a radius of it): a bed lifted
    # against the outlet and held there, whose z_top is the tube's and not the bed's own.
    particles = ctx.particles()
    length = ctx.run.tube_length()
    at_top = np.zeros(times.shape)
    if math.isfinite(length):
        tops = particles.position[:, :, 2] + particles.radius[np.newaxis, :]
        at_top = np.sum(tops >= length - 0.01 * particles.radius[np.newaxis, :], axis=1)
    held = at_top[window]
    top_mean, top_std = stats(top)
    int_mean, int_std = stats(interface)
    summary = {
        "z_top_ini": rest["z_top"] / d, "z_int_ini": rest["z_int"] / d,
        "z_top": top_mean / d, "z_int": int_mean / d,
        "sigma_ztop": top_std / d, "sigma_zint": int_std / d,
        "rest_time": rest["time"], "window_start": ctx.flow_start + after,
        "t_inv": after if source == "t_inv" else math.nan,
        "window_source": source, "window_samples": int(window.sum()),
        "beads_at_top": float(held.mean()) if held.size else math.nan,
        # z_top within a bead diameter of the tube's top: the plug against it sets it.
        "top_is_tube": bool(math.isfinite(length) and top_mean >= length
                            - 2 * float(np.max(particles.radius))),
    }
    return {"times": times, "z_top": top, "z_int": interface, "summary": summary}


def figure(ctx, result):
    fig, ax = plt.subplots(figsize=(style.DOUBLE_COLUMN, 2.5))
    t = result["times"] - ctx.flow_start
    d = ctx.diameter
    s = result["summary"]
    monitor = ctx.run.monitor()
    if monitor is not None and "z_top" in monitor and np.isfinite(monitor["z_top"]).any():
        tm = monitor["time"] - ctx.flow_start
        ax.plot(tm, monitor["z_top"] / d, color="0.8", lw=0.5, zorder=1)
        ax.plot(tm, monitor["z_int"] / d, color="0.8", lw=0.5, zorder=1,
                label="monitor.csv")
    ax.plot(t, result["z_top"] / d, color="k", label=r"$z_{top}/D$", zorder=3)
    ax.plot(t, result["z_int"] / d, color="#CC79A7", label=r"$z_{int}/D$", zorder=3)
    if math.isfinite(s["window_start"]) and s["window_samples"]:
        t0 = s["window_start"] - ctx.flow_start
        ax.axvspan(t0, t[-1], color="0.93", zorder=0, lw=0)
        for key, colour in (("z_top", "k"), ("z_int", "#CC79A7")):
            mean, std = s[key], s["sigma_" + key.replace("_", "")]
            ax.hlines(mean, t0, t[-1], colors=colour, linestyles="--", lw=0.7, zorder=4)
            ax.fill_between([t0, t[-1]], mean - std, mean + std, color=colour, alpha=0.12,
                            lw=0, zorder=2)
    ax.axvline(0.0, color="0.5", lw=0.5, ls=":")
    ax.set_xlabel("$t$ (s)")
    ax.set_ylabel("height / $D$")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper left", ncol=3)
    fig.tight_layout()
    return style.save(fig, ctx.out, "heights")


def main(args):
    ctx = common.Context(args)
    result = analyse(ctx, args.after)
    d = ctx.diameter
    common.write_csv(ctx.path("heights.csv"), ["time_s", "z_top_m", "z_int_m", "z_top_D", "z_int_D"],
                     zip(result["times"].tolist(), result["z_top"].tolist(),
                         result["z_int"].tolist(), (result["z_top"] / d).tolist(),
                         (result["z_int"] / d).tolist()))
    s = result["summary"]
    keys = ("z_top_ini", "z_int_ini", "z_top", "z_int", "sigma_ztop", "sigma_zint")
    common.write_csv(ctx.path("heights_summary.csv"), list(keys) + ["window_start_s"],
                     [[s[k] for k in keys] + [s["window_start"]]])
    png = figure(ctx, result)
    common.print_summary("heights (over D = %g m)" % d, [
        f"at rest (t = {common.seconds(s['rest_time'])} s): z_top,ini/D = {common.fmt(s['z_top_ini'])}, "
        f"z_int,ini/D = {common.fmt(s['z_int_ini'])}",
        f"after the inversion (t ≥ {common.fmt(s['window_start'], 4)} s, from "
        f"{s['window_source']}, {s['window_samples']} snapshots): "
        f"z_top/D = {common.fmt(s['z_top'])} ± {common.fmt(s['sigma_ztop'], 2)}, "
        f"z_int/D = {common.fmt(s['z_int'])} ± {common.fmt(s['sigma_zint'], 2)}",
        f"figure {png}"])
    return {"summary": s, "figures": [png], "tables": [ctx.path("heights_summary.csv")]}
