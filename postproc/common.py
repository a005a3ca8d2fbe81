"""Options and helpers every subcommand shares: the run, the output folder, the flow start,
h_mf, the analysis times, CSV writing and the printed summary."""

import csv
import math
import os

from . import scene
from .runio import Run


def add_run_arguments(parser, times=False):
    parser.add_argument("run_dir", metavar="RUN_DIR", help="the run folder")
    parser.add_argument("--out", help="output folder (default RUN_DIR/post)")
    parser.add_argument("--flow-start", type=float, default=None,
                        help="time the inflow starts, s (default 0: a run's flow stage "
                             "starts its clock with the inflow)")
    parser.add_argument("--hmf", type=float, default=None,
                        help="bed height at minimum fluidization for scaling, m (default: the "
                             "paper's value for its four beds, else z_top at rest)")
    if times:
        parser.add_argument("--times", default=None,
                            help="comma-separated times after the flow start, s "
                                 "(default: every 3 s)")


class Context:
    def __init__(self, args):
        self.args = args
        self.run = Run(args.run_dir)
        self.out = args.out or os.path.join(args.run_dir, "post")
        os.makedirs(self.out, exist_ok=True)
        self.flow_start = (args.flow_start if getattr(args, "flow_start", None) is not None
                           else self.run.flow_start())
        self.diameter = self.run.tube_diameter()
        self._hmf = None

    def particles(self):
        return self.run.particles()

    def hmf(self):
        """(h_mf in m, where it came from)."""
        if self._hmf is None:
            if getattr(self.args, "hmf", None) is not None:
                self._hmf = (self.args.hmf, "--hmf")
            elif scene.paper_hmf(self.run.species_counts()) is not None:
                counts = self.run.species_counts()
                self._hmf = (scene.paper_hmf(counts),
                             f"the paper's case {scene.case_name(counts)}")
            else:
                from . import heights
                rest = heights.at_rest(self)
                self._hmf = (rest["z_top"], "z_top at rest")
        return self._hmf

    def analysis_times(self):
        """Times (absolute, s) of the figures 'at given times'."""
        particles = self.particles()
        text = getattr(self.args, "times", None)
        if text:
            return [self.flow_start + t for t in scene.parse_times(text)]
        start = max(self.flow_start, float(particles.times[0]))
        times = scene.default_times(start, float(particles.times[-1]))
        return times or [float(particles.times[-1])]

    def path(self, name):
        return os.path.join(self.out, name)


def write_csv(path, header, rows):
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow([_cell(v) for v in row])
    return path


def read_csv(path):
    """The rows of a CSV written by write_csv, as dicts; numbers as floats (nan kept)."""
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        for key, value in row.items():
            try:
                row[key] = float(value)
            except (TypeError, ValueError):
                pass
    return rows


def earlier_rows(folder, name, present):
    """The rows of folder/name (a table an earlier call wrote, e.g. the committed records of
    a campaign run in parts) whose run is not among `present`, the runs analysed now."""
    if not folder:
        return []
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        return []
    return [r for r in read_csv(path) if r.get("run") not in present]


def add_earlier_argument(parser):
    parser.add_argument("--earlier", default=None, metavar="DIR",
                        help="a folder with this tool's CSV from earlier runs (e.g. a campaign's "
                             "committed records): its rows of runs not given here are added")


def _cell(value):
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return value


def seconds(value):
    """A time for labels: 3 significant digits, never '-0'."""
    text = f"{value:.3g}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def fmt(value, digits=3):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}g}"


def print_summary(title, lines):
    print(f"== {title}")
    for line in lines:
        print("   " + line)
