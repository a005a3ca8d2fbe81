"""fields: cross-section averages (volume-weighted over the cells of each axial layer) of the
fluid volume fraction ε, the axial velocity U_z and the pressure p against height at given
times (default every 3 s from the flow start, the nearest field snapshot), and the bed pressure
drop against time (monitor.csv's pressure_drop, inlet minus outlet; from the field snapshots
where there is no monitor) with the buoyant weight of the bed per tube section marked,
W = Σ N_i V_i (ρ_i − ρ_f) g / A."""

import math

import numpy as np

from . import common, geometry, style
from .runio import read_fields
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser, times=True)


def layers(fields):
    """Cell layers by centre height: (layer index per cell, layer heights, cell volumes)."""
    centres = fields.points[fields.cells].mean(axis=1)
    volume = geometry.hexahedron_volumes(fields.points, fields.cells)
    z = centres[:, 2]
    scale = max(float(np.ptp(z)), 1e-30)
    keys = np.round(z / scale * 1e9).astype(np.int64)  # equal heights up to round-off
    unique, index = np.unique(keys, return_inverse=True)
    heights = np.bincount(index, weights=z * volume) / np.bincount(index, weights=volume)
    return index, heights, volume


def cross_section_averages(values, index, volume):
    weights = np.bincount(index, weights=volume)
    return np.bincount(index, weights=values * volume) / weights


def buoyant_weight(run):
    """Submerged weight of all particles per tube cross-section, Pa."""
    total = 0.0
    for s in run.species():
        volume = math.pi * float(s["diameter"]) ** 3 / 6.0
        total += int(s.get("count", 0)) * volume * (float(s["density"]) - run.fluid_density())
    return total * run.gravity() / run.tube_area()


def main(args):
    ctx = common.Context(args)
    path = ctx.run.path("fields.h5")
    fields = read_fields(path)
    index, heights, volume = layers(fields)
    if args.times:
        times = [ctx.flow_start + t for t in common.scene.parse_times(args.times)]
    else:
        times = common.scene.default_times(max(ctx.flow_start, float(fields.times[0])),
                                           float(fields.times[-1])) or [float(fields.times[-1])]
    chosen = sorted(set(int(np.argmin(np.abs(fields.times - t))) for t in times))
    fig, axes = plt.subplots(1, 4, figsize=(style.DOUBLE_COLUMN, 2.6),
                             gridspec_kw={"width_ratios": [1, 1, 1, 1.6]})
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(chosen)))
    rows = []
    for colour, i in zip(colours, chosen):
        data = fields.read(path, i)
        eps = cross_section_averages(data["eps"], index, volume)
        uz = cross_section_averages(data["U"][:, 2], index, volume)
        p = cross_section_averages(data["p"], index, volume)
        label = f"{common.seconds(fields.times[i] - ctx.flow_start)} s"
        for ax, values in zip(axes[:3], (eps, uz, p)):
            ax.plot(values, heights / ctx.diameter, color=colour, label=label)
        for k in range(len(heights)):
            rows.append((float(fields.times[i]), float(heights[k]), float(eps[k]), float(uz[k]),
                         float(p[k])))
    for ax, label in zip(axes[:3], (r"$\langle\varepsilon\rangle$", r"$\langle U_z\rangle$ (m/s)",
                                    r"$\langle p\rangle$ (Pa)")):
        ax.set_xlabel(label)
    axes[0].set_ylabel("$z/D$")
    axes[0].legend(loc="best", fontsize=6)

    monitor = ctx.run.monitor()
    weight = buoyant_weight(ctx.run)
    if monitor is not None and np.isfinite(monitor.get("pressure_drop", np.array([np.nan]))).any():
        t_dp, dp, source = monitor["time"], monitor["pressure_drop"], "monitor.csv"
    else:
        t_dp = fields.times
        dp = np.array([(lambda d: cross_section_averages(d["p"], index, volume))(fields.read(path, i))
                       for i in range(len(fields.times))])
        dp = dp[:, 0] - dp[:, -1]
        source = "fields.h5 (bottom minus top layer)"
    ax = axes[3]
    ax.plot(t_dp - ctx.flow_start, dp, color="k", lw=0.7, label=r"$\Delta p$")
    ax.axhline(weight, color="#D55E00", ls="--", lw=0.8, label=f"buoyant weight/A = {weight:.0f} Pa")
    ax.set_xlabel("$t$ (s)")
    ax.set_ylabel(r"$\Delta p$ (Pa)")
    ax.legend(loc="best", fontsize=6)
    fig.tight_layout()
    png = style.save(fig, ctx.out, "fields")
    common.write_csv(ctx.path("fields_profiles.csv"),
                     ["time_s", "z_m", "eps", "Uz_m_s", "p_Pa"], rows)
    common.write_csv(ctx.path("pressure_drop.csv"), ["time_s", "pressure_drop_Pa"],
                     zip(np.asarray(t_dp).tolist(), np.asarray(dp).tolist()))
    after = np.asarray(t_dp) >= ctx.flow_start
    mean_dp = float(np.nanmean(np.asarray(dp)[after])) if after.any() else math.nan
    common.print_summary("fields", [
        f"{len(heights)} layers, snapshots at " + ", ".join(
            f"{fields.times[i] - ctx.flow_start:.3g}" for i in chosen) + " s",
        f"pressure drop from {source}: mean {common.fmt(mean_dp, 4)} Pa after the flow start; "
        f"buoyant bed weight / A = {weight:.4g} Pa (ratio {common.fmt(mean_dp / weight, 3)})",
        f"figure {png}"])
    return {"figures": [png], "tables": [ctx.path("pressure_drop.csv")],
            "pressure_drop_mean": mean_dp, "buoyant_weight": weight}
