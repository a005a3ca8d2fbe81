"""python3 -m postproc SUBCOMMAND RUN_DIR [options]: see postproc/README.md."""

import argparse
import importlib
import sys

from . import SUBCOMMANDS
from .runio import RunError

HELP = {
    "heights": "z_top/D and z_int/D against time; at rest and after the inversion",
    "profiles": "solid volume fraction of each species against height at given times",
    "trajectories": "paths of chosen or typical particles, H/D against x/R",
    "distances": "distance travelled per particle until t_inv, per species over h_mf",
    "inversion": "inversion time t_inv, its threshold sensitivity, A = t_inv Ū/h_mf",
    "contacts": "the contact-force network at given times",
    "snapshots": "side views of the bed at given times, in one strip",
    "movie": "an animation of the whole run (MP4 with ffmpeg, else GIF)",
    "fields": "cross-section averages of ε, U_z, p; bed pressure drop against time",
    "compare": "bed heights of runs against the experiment (or another table)",
    "equilibrium": "bed heights the drag laws predict for a fully fluidized, segregated bed",
    "support": "what carries the bed (Δp/W), its mobility and gaps: fluidized, jammed or plugs",
    "table": "one row per run: heights, distances, t_inv, A, wall time and ranks (the paper's table)",
    "report": "all of the above, and RUN_DIR/post/report.md with the figures",
    "stability": "the map of a stability study (DIR/results.csv): outcome and error per point",
    "pareto": "speed against accuracy over a sweep (SWEEP_DIR): cost, errors, Pareto front",
}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m postproc",
                                     description="Post-processing of tubebed runs.")
    commands = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", required=True)
    modules = {}
    for name in SUBCOMMANDS:
        module = importlib.import_module(f"postproc.{name}")
        sub = commands.add_parser(name, help=HELP[name], description=module.__doc__,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(sub)
        modules[name] = module
    args = parser.parse_args(argv)
    try:
        result = modules[args.command].main(args)
    except RunError as error:
        print(f"postproc {args.command}: {error}", file=sys.stderr)
        return 2
    # report: the sections that failed are named above; the rest of the report is written.
    if isinstance(result, dict) and result.get("failed"):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
