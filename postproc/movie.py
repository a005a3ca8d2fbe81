"""movie: an animation of the whole run, the bed seen from the side as in `snapshots` (spheres
to scale, coloured by species, the tube walls marked) with the time since the flow start shown,
one frame per particle snapshot (every n-th when there are more than --max-frames). Written as
MP4 through ffmpeg when matplotlib finds it (Debian's ffmpeg package), else as an animated GIF
(Pillow, which Debian's matplotlib depends on)."""

import os

import numpy as np
from matplotlib import animation

from . import common
from .runio import RunError
from .snapshots import draw_side_view
from .style import plt


def add_arguments(parser):
    common.add_run_arguments(parser)
    parser.add_argument("--fps", type=float, default=10.0, help="frames per second (default 10)")
    parser.add_argument("--max-frames", type=int, default=300,
                        help="at most this many frames (default 300)")
    parser.add_argument("--format", choices=("auto", "mp4", "gif"), default="auto",
                        help="auto: MP4 when ffmpeg is available, else GIF")


def frame_indices(count, max_frames):
    """Every snapshot, or every n-th (the last one always kept) to stay within max_frames."""
    stride = max(1, int(np.ceil(count / max(1, max_frames))))
    indices = list(range(0, count, stride))
    if indices[-1] != count - 1:
        indices.append(count - 1)
    return indices


def main(args):
    ctx = common.Context(args)
    particles = ctx.particles()
    radius_tube = ctx.diameter / 2
    indices = frame_indices(len(particles.times), args.max_frames)
    tops = particles.position[:, :, 2] + particles.radius[None, :]
    height = float(np.nanmax(tops)) * 1.08 + 0.002
    panel_width = 2 * radius_tube * 1.25
    fig, ax = plt.subplots(figsize=(2.2, max(2.5, min(6.0, 2.2 * height / panel_width))))
    use_ffmpeg = args.format == "mp4" or (args.format == "auto"
                                          and animation.writers.is_available("ffmpeg"))
    if args.format == "mp4" and not animation.writers.is_available("ffmpeg"):
        raise RunError("movie --format mp4: ffmpeg not found (apt-get install ffmpeg)")

    def draw(k):
        ax.clear()
        i = indices[k]
        draw_side_view(ax, particles.position[i], particles.radius, particles.species,
                       radius_tube, panel_width, height)
        ax.set_xticks([])
        ax.set_ylabel("$z$ (mm)")
        ax.set_title(f"t = {particles.times[i] - ctx.flow_start:.2f} s", fontsize="small")
        return []

    movie = animation.FuncAnimation(fig, draw, frames=len(indices), blit=False)
    name = "movie.mp4" if use_ffmpeg else "movie.gif"
    path = os.path.join(ctx.out, name)
    writer = (animation.FFMpegWriter(fps=args.fps) if use_ffmpeg
              else animation.PillowWriter(fps=args.fps))
    movie.save(path, writer=writer, dpi=100)
    plt.close(fig)
    common.print_summary("movie", [
        f"{len(indices)} frames of {len(particles.times)} snapshots, "
        f"t = {particles.times[indices[0]] - ctx.flow_start:.2f} .. "
        f"{particles.times[indices[-1]] - ctx.flow_start:.2f} s, {args.fps:g} frames/s",
        f"animation {path}"])
    return {"figures": [], "tables": [], "movies": [path]}
