"""Post-processing of tubebed runs: the measurements of the layer-inversion scene.

Run as ``python3 -m postproc SUBCOMMAND RUN_DIR [options]`` from the repository root; every
subcommand writes PNG figures and CSV tables into ``RUN_DIR/post/`` and prints a short
summary (``stability`` reads the folder of a stability study instead, see
tests/stability/STABILITY.md, and ``pareto`` the folder of a sweep, jobs/sweep.py). The file layout it reads is documented in docs/output.md; the
definitions of what it measures in postproc/README.md.
"""

SUBCOMMANDS = (
    "heights",
    "profiles",
    "trajectories",
    "distances",
    "inversion",
    "contacts",
    "snapshots",
    "movie",
    "fields",
    "compare",
    "equilibrium",
    "support",
    "table",
    "report",
    "stability",
    "pareto",
)
