"""snapshots: side views of the bed at given times (default every 3 s from the flow start) in
one strip, as the paper's snapshot figures: every sphere drawn to scale in the x–z plane seen
from −y, coloured by species and shaded by depth (far spheres paler, drawn first), the tube
walls marked."""

import matplotlib.colors as mcolors
import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from . import common, style
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser, times=True)
    parser.add_argument("--height", type=float, default=None,
                        help="top of the view, m (default: above the highest particle)")


def shaded(kind, depth):
    """Species colour mixed with white by depth in [0 (front), 1 (back)]."""
    base = np.array(mcolors.to_rgb(style.colour(kind)))
    return tuple(base + (1.0 - base) * 0.55 * depth)


def draw_side_view(ax, position, radius, species, radius_tube, panel_width, height):
    """The bed seen from −y into `ax`: spheres to scale (mm), far ones paler and drawn first,
    the tube walls as lines. Particles without a position (NaN) are left out."""
    present = np.isfinite(position[:, 2])
    order = np.argsort(-position[present, 1])  # far (large y) first
    rows = np.flatnonzero(present)[order]
    depth = (position[rows, 1] + radius_tube) / (2 * radius_tube)
    patches = [Circle((position[r, 0] * 1000, position[r, 2] * 1000), radius[r] * 1000)
               for r in rows]
    colours = [shaded(species[r], float(np.clip(d, 0, 1))) for r, d in zip(rows, depth)]
    ax.add_collection(PatchCollection(patches, facecolors=colours, edgecolors="0.15",
                                      linewidths=0.15))
    for side in (-1, 1):
        ax.axvline(side * radius_tube * 1000, color="0.2", lw=1.0)
    ax.set_xlim(-panel_width / 2 * 1000, panel_width / 2 * 1000)
    ax.set_ylim(0, height * 1000)
    ax.set_aspect("equal")


def main(args):
    ctx = common.Context(args)
    particles = ctx.particles()
    times = ctx.analysis_times()
    indices = [particles.index_at(t) for t in times]
    radius_tube = ctx.diameter / 2
    tops = particles.position[indices, :, 2] + particles.radius[None, :]
    height = args.height or float(np.nanmax(tops)) * 1.08 + 0.002
    panel_width = 2 * radius_tube * 1.25
    aspect = height / panel_width
    count = len(indices)
    width = min(style.DOUBLE_COLUMN, 0.25 + count * 3.0 / aspect + 0.1 * count)
    fig, axes = plt.subplots(1, count, figsize=(width, 3.2), sharey=True, squeeze=False)
    for ax, i in zip(axes[0], indices):
        draw_side_view(ax, particles.position[i], particles.radius, particles.species,
                       radius_tube, panel_width, height)
        ax.set_title(f"{common.seconds(particles.times[i] - ctx.flow_start)} s", fontsize="small")
        ax.set_xticks([-radius_tube * 1000, radius_tube * 1000])  # "0" between them crowds narrow panels
        ax.set_xticklabels(["$-R$", "$R$"])
        ax.tick_params(top=False, right=False)
        for spine in ("top", "right"):
            ax.spines[spine].set_visible(False)
        if ax is not axes[0][0]:
            ax.spines["left"].set_visible(False)
            ax.tick_params(left=False)
    axes[0][0].set_ylabel("$z$ (mm)")
    handles = [Line2D([], [], ls="", marker="o", ms=6, mfc=style.colour(k), mec="0.15", mew=0.3)
               for k in sorted(set(particles.species))]
    fig.legend(handles, [ctx.run.species_name(int(k)) for k in sorted(set(particles.species))],
               loc="upper center", ncol=len(handles), bbox_to_anchor=(0.5, 1.04))
    fig.tight_layout(w_pad=0.3)
    png = style.save(fig, ctx.out, "snapshots")
    common.print_summary("snapshots", [
        "times " + ", ".join(common.seconds(particles.times[i] - ctx.flow_start) for i in indices)
        + " s",
        f"figure {png}"])
    return {"figures": [png], "tables": []}
