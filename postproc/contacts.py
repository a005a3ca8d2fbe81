"""contacts: the contact-force network at given times (default every 3 s from the flow start;
the nearest snapshot with a `contacts` list), as the paper's figures: a line between the
centres of every pair of particles in contact, seen from −y, coloured and thickened by the
force it carries; contacts with a wall (negative id) as a dot on the particle, coloured the
same way. One colour scale for all panels."""

import math

import matplotlib.colors as mcolors
import numpy as np
from matplotlib.collections import LineCollection

from . import common, style
from .runio import RunError, read_contacts
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser, times=True)


def network(ctx, time):
    """(snapshot time, segments (M,2,2) in m, pair forces, wall points (W,2), wall forces)."""
    found = read_contacts(ctx.run.path("particles.h5"), time)
    if found is None:
        raise RunError("particles.h5 holds no contact lists (output.contacts_interval = 0?)")
    t, id_a, id_b, force = found
    particles = ctx.particles()
    i = particles.index_at(t)
    xz = particles.position[i][:, [0, 2]]
    row = {int(k): r for r, k in enumerate(particles.ids)}
    pairs = (id_a >= 0) & (id_b >= 0)
    segments = np.array([[xz[row[int(a)]], xz[row[int(b)]]] for a, b in zip(id_a[pairs],
                                                                            id_b[pairs])])
    walls = ~pairs
    owners = np.where(id_a[walls] >= 0, id_a[walls], id_b[walls])
    wall_points = np.array([xz[row[int(k)]] for k in owners]).reshape(-1, 2)
    return t, segments.reshape(-1, 2, 2), force[pairs], wall_points, force[walls]


def main(args):
    ctx = common.Context(args)
    nets = [network(ctx, t) for t in ctx.analysis_times()]
    forces = np.concatenate([np.concatenate([n[2], n[4]]) for n in nets])
    positive = forces[forces > 0]
    norm = mcolors.LogNorm(vmin=max(float(np.percentile(positive, 2)), 1e-12),
                           vmax=float(positive.max())) if positive.size else mcolors.Normalize(0, 1)
    cmap = plt.get_cmap("inferno_r")
    radius_tube = ctx.diameter / 2
    tops = [float(np.max(n[1][:, :, 1])) if len(n[1]) else 0.01 for n in nets]
    height = max(tops) * 1.1 + 0.005
    fig, axes = plt.subplots(1, len(nets), figsize=(min(style.DOUBLE_COLUMN, 0.9 + 1.0 * len(nets)),
                                                    3.4), sharey=True, squeeze=False)
    rows = []
    for ax, (t, segments, pair_force, wall_points, wall_force) in zip(axes[0], nets):
        order = np.argsort(pair_force)  # strong chains on top
        widths = 0.2 + 1.3 * np.clip(norm(pair_force[order]), 0, 1)
        ax.add_collection(LineCollection(segments[order] * 1000, colors=cmap(norm(pair_force[order])),
                                         linewidths=widths, capstyle="round"))
        if len(wall_points):
            ax.scatter(wall_points[:, 0] * 1000, wall_points[:, 1] * 1000, s=4,
                       c=cmap(norm(wall_force)), linewidths=0)
        for side in (-1, 1):
            ax.axvline(side * radius_tube * 1000, color="0.3", lw=1.0)
        ax.set_xlim(-radius_tube * 1250, radius_tube * 1250)
        ax.set_ylim(0, height * 1000)
        ax.set_aspect("equal")
        ax.set_title(f"{common.seconds(t - ctx.flow_start)} s")
        ax.set_xticks([-radius_tube * 1000, 0, radius_tube * 1000])
        ax.set_xticklabels(["$-R$", "0", "$R$"])
        all_forces = np.concatenate([pair_force, wall_force])
        rows.append((t, len(pair_force), len(wall_force),
                     float(all_forces.mean()) if all_forces.size else math.nan,
                     float(all_forces.max()) if all_forces.size else math.nan))
    axes[0][0].set_ylabel("$z$ (mm)")
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes[0].tolist(),
                       shrink=0.6, pad=0.02)
    bar.set_label("contact force (N)")
    png = style.save(fig, ctx.out, "contacts")
    common.write_csv(ctx.path("contacts.csv"),
                     ["time_s", "particle_contacts", "wall_contacts", "mean_force_N",
                      "max_force_N"], rows)
    common.print_summary("contacts", [
        f"t = {common.seconds(r[0] - ctx.flow_start)} s: {r[1]} particle and {r[2]} wall "
        f"contacts, mean force {common.fmt(r[3])} N, max {common.fmt(r[4])} N" for r in rows]
        + [f"figure {png}"])
    return {"figures": [png], "tables": [ctx.path("contacts.csv")]}
