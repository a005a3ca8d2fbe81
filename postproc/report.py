"""report: runs every analysis on one run and writes RUN_DIR/post/report.md with the printed
summaries, the tables and the figures embedded. A subcommand that cannot run (no reference row
for this bed) is reported as such, the others still run; the fluid fields are skipped with a
note when the run wrote no fields.h5 (a DEM-only run)."""

import argparse
import contextlib
import io
import os
import traceback

from . import (common, compare, contacts, distances, fields, heights, inversion, movie,
               profiles, snapshots, support, trajectories)

SECTIONS = (
    ("Bed heights", "heights", heights),
    ("Inversion time", "inversion", inversion),
    ("Solid volume fraction profiles", "profiles", profiles),
    ("Snapshots", "snapshots", snapshots),
    ("Contact-force network", "contacts", contacts),
    ("Distance travelled", "distances", distances),
    ("Trajectories", "trajectories", trajectories),
    ("Fluid fields", "fields", fields),
    ("What carries the bed", "support", support),
    ("Animation", "movie", movie),
)


def add_arguments(parser):
    common.add_run_arguments(parser, times=True)


def _namespace(args, module):
    """The subcommand's own defaults, overridden by the options given to report."""
    parser = argparse.ArgumentParser()
    module.add_arguments(parser)
    argv = [args.run_dir]
    for option in ("out", "flow_start", "hmf", "times"):
        value = getattr(args, option, None)
        if value is not None and any(a.dest == option for a in parser._actions):
            argv += ["--" + option.replace("_", "-"), str(value)]
    return parser.parse_args(argv)


def main(args):
    out = args.out or os.path.join(args.run_dir, "post")
    os.makedirs(out, exist_ok=True)
    ctx = common.Context(args)
    parts = [f"# tubebed report: {ctx.run.name}", "",
             f"Run folder `{os.path.abspath(args.run_dir)}`; tube diameter D = {ctx.diameter:g} m; "
             f"flow start t = {ctx.flow_start:g} s (times below are from the flow start). "
             "Definitions: postproc/README.md.", ""]
    failed = []
    for title, name, module in SECTIONS + (("Comparison with the experiment", "compare", compare),):
        if module is fields and not os.path.exists(ctx.run.path("fields.h5")):
            # A DEM-only run (physics.fluid: false) writes no fields: nothing is missing.
            message = "no fields.h5 (the run solved no fluid)"
            print(f"== {name}: skipped ({message})")
            parts += [f"## {title}", "", f"Skipped: {message}.", ""]
            continue
        monitor = ctx.run.monitor() if module is support else None
        if module is support and (monitor is None or "pressure_drop" not in monitor):
            message = "no monitor.csv with the pressure drop (the run solved no fluid)"
            print(f"== {name}: skipped ({message})")
            parts += [f"## {title}", "", f"Skipped: {message}.", ""]
            continue
        buffer = io.StringIO()
        try:
            if module is compare:
                sub = argparse.Namespace(run_dir=[args.run_dir], reference=compare.scene.REFERENCE_TABLE,
                                         case=None, out=out, flow_start=args.flow_start)
            else:
                sub = _namespace(args, module)
            with contextlib.redirect_stdout(buffer):
                result = module.main(sub)
        except Exception as error:  # a missing input ends only this section
            print(buffer.getvalue(), end="")
            message = f"{type(error).__name__}: {error}"
            print(f"== {name}: not done ({message})")
            parts += [f"## {title}", "", f"Not done: {message}", ""]
            failed.append(name)
            if os.environ.get("POSTPROC_DEBUG"):
                traceback.print_exc()
            continue
        text = buffer.getvalue()
        print(text, end="")
        parts += [f"## {title}", "", "```", text.rstrip(), "```", ""]
        if module in (compare, support):
            parts += [result["markdown"], ""]
        for figure in result.get("figures", []):
            parts += [f"![{name}]({os.path.relpath(figure, out)})", ""]
        for clip in result.get("movies", []):
            link = os.path.relpath(clip, out)
            parts += [f"![{name}]({link})" if clip.endswith(".gif") else f"[{link}]({link})", ""]
        for table in result.get("tables", []):
            parts += [f"Table: [{os.path.basename(table)}]({os.path.relpath(table, out)})", ""]
    path = os.path.join(out, "report.md")
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("\n".join(parts))
    print(f"report: {path}" + (f" (not done: {', '.join(failed)})" if failed else ""))
    return {"path": path, "failed": failed}
