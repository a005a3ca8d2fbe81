"""Figure style shared by every subcommand: sizes for a journal column, one colour per
species throughout, PNG at print resolution. matplotlib runs without a display (Agg)."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SINGLE_COLUMN = 3.5  # in, a journal column
DOUBLE_COLUMN = 7.2  # in, the full page width
DPI = 300

# Colour-blind safe (Okabe-Ito): species 1 vermilion, species 2 blue, then the rest.
SPECIES_COLOURS = {1: "#D55E00", 2: "#0072B2", 3: "#009E73", 4: "#CC79A7", 5: "#E69F00"}

plt.rcParams.update({
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "axes.linewidth": 0.6,
    "lines.linewidth": 1.0,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "legend.frameon": False,
    "savefig.dpi": DPI,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
    "mathtext.fontset": "dejavuserif",
})


def colour(kind):
    return SPECIES_COLOURS.get(int(kind), "#555555")


def save(fig, out_dir, name):
    """Writes out_dir/name.png and returns its path."""
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, name + ".png")
    fig.savefig(path)
    plt.close(fig)
    return path
