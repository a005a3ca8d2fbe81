"""profiles: the solid volume fraction of each species against height at given times (default
every 3 s from the flow start), from the particle geometry: each sphere adds the volume it has
in each horizontal slice of the tube (exact sphere-slice volumes), over the slice volume."""

import numpy as np

from . import common, geometry, style
from .style import plt

BIN = 0.001  # m


def add_arguments(parser):
    common.add_run_arguments(parser, times=True)
    parser.add_argument("--bin", type=float, default=BIN, help=f"slice thickness, m (default {BIN})")


def compute(ctx, times, bin_width=BIN):
    particles = ctx.particles()
    tops = particles.position[:, :, 2] + particles.radius[None, :]
    height = float(np.nanmax(tops)) if np.isfinite(tops).any() else 0.1
    edges = np.arange(0.0, height + bin_width, bin_width)
    kinds = sorted(set(int(k) for k in particles.species))
    out = []
    for time in times:
        i = particles.index_at(time)
        z = particles.position[i, :, 2]
        present = np.isfinite(z)
        phi = geometry.species_profiles(edges, z[present], particles.radius[present],
                                        particles.species[present], ctx.run.tube_area(), kinds)
        out.append({"time": float(particles.times[i]), "phi": phi})
    return edges, kinds, out


def figure(ctx, edges, kinds, profiles):
    count = len(profiles)
    width = min(style.DOUBLE_COLUMN, 1.0 + 1.0 * count)
    fig, axes = plt.subplots(1, count, figsize=(width, 3.0), sharey=True, squeeze=False)
    centres = 0.5 * (edges[1:] + edges[:-1]) / ctx.diameter
    phi_max = max(max(float(p["phi"][k].max()) for k in kinds) for p in profiles)
    for ax, profile in zip(axes[0], profiles):
        for kind in kinds:
            ax.plot(profile["phi"][kind], centres, color=style.colour(kind),
                    label=ctx.run.species_name(kind))
        ax.set_title(f"$t$ = {common.seconds(profile['time'] - ctx.flow_start)} s")
        ax.set_xlim(0, max(0.05, 1.1 * phi_max))
        ax.set_xlabel(r"$\phi_i$")
    axes[0][0].set_ylabel("$z/D$")
    axes[0][0].set_ylim(0, centres[-1] if len(centres) else 1)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(kinds), bbox_to_anchor=(0.5, 1.04))
    fig.tight_layout()
    return style.save(fig, ctx.out, "profiles")


def main(args):
    ctx = common.Context(args)
    times = ctx.analysis_times()
    edges, kinds, profiles = compute(ctx, times, args.bin)
    centres = 0.5 * (edges[1:] + edges[:-1])
    header = ["z_m", "z_D"] + [f"phi{k}_t{p['time'] - ctx.flow_start + 0.0:.3f}"
                               for p in profiles for k in kinds]
    columns = [centres, centres / ctx.diameter] + [p["phi"][k] for p in profiles for k in kinds]
    common.write_csv(ctx.path("profiles.csv"), header, zip(*[c.tolist() for c in columns]))
    png = figure(ctx, edges, kinds, profiles)
    lines = []
    for p in profiles:
        peak = ", ".join(f"max φ{k} = {p['phi'][k].max():.3f} at z/D = "
                         f"{centres[int(np.argmax(p['phi'][k]))] / ctx.diameter:.2f}" for k in kinds)
        lines.append(f"t = {common.seconds(p['time'] - ctx.flow_start)} s: {peak}")
    lines.append(f"figure {png}")
    common.print_summary(f"profiles ({args.bin * 1000:g} mm slices)", lines)
    return {"figures": [png], "tables": [ctx.path("profiles.csv")]}
