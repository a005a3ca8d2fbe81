"""inversion: the inversion time t_inv and A = t_inv Ū / h_mf.

Criterion (postproc/README.md): the separation S(t) = z̄₂ − z̄₁ of the centroids of the two
species' volume-fraction profiles (the mean centre heights: a sphere's slice volumes integrate
to its centre) goes from S_ini at rest (< 0: species 2 below) to S_fin, its mean over the last
quarter of the run after the flow start. The progress Ψ = (S − S_ini)/(S_fin − S_ini), smoothed
by a centred moving average over 0.5 s, reaches the threshold θ = 0.9 at t_inv (linear
interpolation between snapshots, measured from the flow start). Ψ rises steeply through θ, so
t_inv moves little with θ; the table of θ = 0.8 ... 0.95 shows by how much.
"""

import math

import numpy as np

from . import common, style
from .style import plt

THRESHOLD = 0.9
SENSITIVITY = (0.8, 0.85, 0.9, 0.95)
SMOOTHING = 0.5  # s
FINAL_FRACTION = 0.25


def add_arguments(parser):
    common.add_run_arguments(parser)
    parser.add_argument("--threshold", type=float, default=THRESHOLD,
                        help=f"progress that counts as complete (default {THRESHOLD})")
    parser.add_argument("--smooth", type=float, default=SMOOTHING,
                        help=f"moving-average window, s (default {SMOOTHING})")


def separation(particles):
    """S(t) = mean centre height of species 2 minus that of species 1, per snapshot."""
    z = particles.position[:, :, 2]
    s1 = np.nanmean(z[:, particles.species == 1], axis=1)
    s2 = np.nanmean(z[:, particles.species == 2], axis=1)
    return s2 - s1


def moving_average(times, values, window):
    """Centred average over the samples within ±window/2 of each time."""
    if window <= 0:
        return values.copy()
    cumulative = np.concatenate(([0.0], np.cumsum(values)))
    lo = np.searchsorted(times, times - window / 2 - 1e-12, side="left")
    hi = np.searchsorted(times, times + window / 2 + 1e-12, side="right")
    return (cumulative[hi] - cumulative[lo]) / (hi - lo)


def crossing_time(times, values, threshold, start):
    """First time ≥ start at which values reach threshold (linear interpolation), or NaN."""
    after = np.flatnonzero((times >= start) & (values >= threshold))
    if after.size == 0:
        return math.nan
    i = int(after[0])
    if i == 0 or times[i - 1] < start - 1e-12 or values[i - 1] >= threshold:
        return float(times[i])
    fraction = (threshold - values[i - 1]) / (values[i] - values[i - 1])
    return float(times[i - 1] + fraction * (times[i] - times[i - 1]))


def analyse(ctx, threshold=THRESHOLD, smoothing=SMOOTHING):
    particles = ctx.particles()
    times = particles.times
    s = separation(particles)
    before = np.flatnonzero(times <= ctx.flow_start + 1e-12)
    rest_index = int(before[-1]) if before.size else 0
    s_ini = float(s[rest_index])
    end = float(times[-1])
    final = times >= end - FINAL_FRACTION * (end - ctx.flow_start) - 1e-12
    s_fin = float(np.mean(s[final]))
    result = {"S_ini": s_ini, "S_fin": s_fin, "times": times, "S": s, "threshold": threshold,
              "smoothing": smoothing, "final_window_start": float(times[final][0])}
    span = s_fin - s_ini
    # Species 1 must end below species 2 (S_fin > 0): a bed that only shifted (a plug held by
    # the wall) raises S a little and would otherwise cross any threshold of Ψ at once.
    if not (span > 0 and s_fin > 0) or end <= ctx.flow_start:
        result.update(status="no inversion (species 1 does not end below species 2)",
                      t_inv=math.nan, A=math.nan, sensitivity={}, psi=np.full_like(s, math.nan),
                      psi_smooth=np.full_like(s, math.nan), plateau_std=math.nan)
        return result
    psi = (s - s_ini) / span
    psi_smooth = moving_average(times, psi, smoothing)
    sensitivity = {}
    for theta in sorted(set(SENSITIVITY) | {threshold}):
        sensitivity[theta] = crossing_time(times, psi_smooth, theta, ctx.flow_start) - ctx.flow_start
    t_inv = sensitivity[threshold]
    hmf, hmf_source = ctx.hmf()
    velocity = ctx.run.inlet_velocity()
    plateau_std = float(np.std(psi[final]))
    status = "inverted"
    if math.isfinite(t_inv) and ctx.flow_start + t_inv > result["final_window_start"]:
        status = "inverted late (t_inv falls in the final window: run longer)"
    elif not math.isfinite(t_inv):
        status = "not complete"
    result.update(status=status, t_inv=t_inv, A=t_inv * velocity / hmf, hmf=hmf,
                  hmf_source=hmf_source, velocity=velocity, sensitivity=sensitivity, psi=psi,
                  psi_smooth=psi_smooth, plateau_std=plateau_std)
    return result


def figure(ctx, result):
    fig, axes = plt.subplots(1, 2, figsize=(style.DOUBLE_COLUMN, 2.4))
    particles = ctx.particles()
    t = result["times"] - ctx.flow_start
    z = particles.position[:, :, 2] / ctx.diameter
    ax = axes[0]
    for kind in (1, 2):
        mask = particles.species == kind
        if mask.any():
            ax.plot(t, np.nanmean(z[:, mask], axis=1), color=style.colour(kind),
                    label=ctx.run.species_name(kind))
    ax.set_xlabel("$t$ (s)")
    ax.set_ylabel(r"mean height $\bar z_i / D$")
    ax.legend(loc="best")
    ax = axes[1]
    ax.plot(t, result["psi"], color="0.75", lw=0.6, label=r"$\Psi$")
    ax.plot(t, result["psi_smooth"], color="k", label=rf"$\Psi$, {result['smoothing']:g} s mean")
    ax.axhline(result["threshold"], color="0.4", ls="--", lw=0.6)
    if math.isfinite(result["t_inv"]):
        ax.axvline(result["t_inv"], color="#CC79A7", lw=0.8)
        ax.annotate(rf"$t_{{inv}}$ = {result['t_inv']:.2f} s", (result["t_inv"], 1.12),
                    xytext=(4, 0), textcoords="offset points", fontsize=7, color="#CC79A7")
    ax.set_xlabel("$t$ (s)")
    ax.set_ylabel(r"inversion progress $\Psi$")
    ax.set_ylim(min(-0.1, np.nanmin(result["psi"]) - 0.05) if np.isfinite(result["psi"]).any()
                else -0.1, 1.25)
    ax.legend(loc="center right")
    fig.tight_layout()
    return style.save(fig, ctx.out, "inversion")


def main(args):
    ctx = common.Context(args)
    result = analyse(ctx, args.threshold, args.smooth)
    rows = [(theta, t, t * result.get("velocity", math.nan) / result.get("hmf", math.nan)
             if math.isfinite(t) else math.nan) for theta, t in result["sensitivity"].items()]
    common.write_csv(ctx.path("inversion.csv"), ["threshold", "t_inv_s", "A"], rows)
    common.write_csv(ctx.path("inversion_progress.csv"), ["time_s", "S_m", "psi", "psi_smoothed"],
                     zip(result["times"].tolist(), result["S"].tolist(), result["psi"].tolist(),
                         result["psi_smooth"].tolist()))
    png = figure(ctx, result)
    lines = [f"status: {result['status']}",
             f"t_inv = {common.fmt(result['t_inv'], 4)} s (Ψ ≥ {result['threshold']:g}, "
             f"{result['smoothing']:g} s mean)"]
    if "hmf" in result:
        lines.append(f"A = t_inv·Ū/h_mf = {common.fmt(result['A'], 4)} "
                     f"(Ū = {result['velocity']:g} m/s, h_mf = {result['hmf']:g} m from "
                     f"{result['hmf_source']})")
        lines.append("threshold sensitivity: " + ", ".join(
            f"θ={theta:g}: {common.fmt(t, 4)} s" for theta, t in result["sensitivity"].items()))
    lines.append(f"figure {png}")
    common.print_summary("inversion", lines)
    return {"result": result, "figures": [png], "tables": [ctx.path("inversion.csv")]}
