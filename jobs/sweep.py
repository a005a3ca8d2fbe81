#!/usr/bin/env python3
"""Parameter sweeps: one validated case per point of a grid, run locally or as a Slurm array.

    jobs/sweep.py BASE_CASE GRID.yaml OUT_DIR [--one-at-a-time] [--local [-j N] [-n RANKS]]
                                              [--slurm [--sbatch-args "..."]]

GRID.yaml maps case keys (as for `tubebed --set`, e.g. fluid.inlet_velocity or
species[2].count) to lists of values:

    fluid.inlet_velocity: [0.137, 0.164]
    species[1].count:
      - 150
      - 250

The points are every combination (default) or, with --one-at-a-time, the base case plus one
key changed at a time. Each point gets a folder OUT_DIR/<name>/ (names from the values, unique)
holding case.yaml: the base case resolved with the point's values by `tubebed check`, so it is
validated, self-contained and lists every key. OUT_DIR/points.csv lists the points.
--local runs them here, N at a time, each on RANKS ranks (skipping points whose folder holds
DONE: the sweep resumes where it stopped, and an interrupted coupled point continues from its
checkpoint); --slurm submits one job array (one task a point)
through jobs/slurm/run-case.sbatch. Without either, the cases are only written.
TUBEBED_BIN names the executable (default build/bin/tubebed of this checkout).
"""

import argparse
import concurrent.futures
import itertools
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class GridError(Exception):
    pass


def parse_value_list(text, line_number):
    text = text.strip()
    if not (text.startswith("[") and text.endswith("]")):
        raise GridError(f"line {line_number}: expected a list [a, b, ...], got '{text}'")
    items = [item.strip() for item in text[1:-1].split(",")]
    if any(not item for item in items):
        raise GridError(f"line {line_number}: empty value in '{text}'")
    return items


def parse_grid(text):
    """The grid: {key: [value text, ...]} in file order, from the YAML subset above."""
    grid = {}
    current = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(" #")[0].rstrip() if not raw.lstrip().startswith("#") else ""
        if not line.strip():
            continue
        if line.startswith((" ", "\t")):
            item = line.strip()
            if current is None or not item.startswith("- "):
                raise GridError(f"line {number}: expected '- value' under a key, got '{item}'")
            grid[current].append(item[2:].strip())
            continue
        key, colon, rest = line.partition(":")
        key = key.strip()
        if not colon or not re.fullmatch(r"[A-Za-z_][\w.\[\]]*", key):
            raise GridError(f"line {number}: expected 'key: [values]', got '{line}'")
        if key in grid:
            raise GridError(f"line {number}: key '{key}' given twice")
        grid[key] = parse_value_list(rest, number) if rest.strip() else []
        current = None if rest.strip() else key
    for key, values in grid.items():
        if not values:
            raise GridError(f"key '{key}' has no values")
    if not grid:
        raise GridError("the grid is empty")
    return grid


def points_of(grid, one_at_a_time):
    """Each point as a list of (key, value text)."""
    if not one_at_a_time:
        keys = list(grid)
        return [list(zip(keys, values)) for values in itertools.product(*grid.values())]
    points = [[]]  # the base case itself
    for key, values in grid.items():
        points.extend([[(key, value)] for value in values])
    return points


def name_of(point):
    if not point:
        return "base"
    parts = []
    for key, value in point:
        short = key.split(".")[-1]
        parts.append(re.sub(r"[^\w.+=-]", "_", f"{short}={value}").replace("[", "").replace("]", ""))
    return "__".join(parts)


def tubebed_binary():
    return os.environ.get("TUBEBED_BIN", os.path.join(ROOT, "build", "bin", "tubebed"))


def write_cases(base_case, grid, out_dir, one_at_a_time):
    """Writes OUT_DIR/<name>/case.yaml per point (validated); returns [(name, point)]."""
    points = points_of(grid, one_at_a_time)
    names = [name_of(point) for point in points]
    seen = {}
    for i, name in enumerate(names):  # values that sanitize alike get a number
        if name in seen:
            names[i] = f"{name}__{i}"
        seen[name] = i
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for name, point in zip(names, points):
        folder = os.path.join(out_dir, name)
        os.makedirs(folder, exist_ok=True)
        command = [tubebed_binary(), "check", "--no-cost", base_case]
        for key, value in point:
            command += ["--set", f"{key}={value}"]
        command += ["--set", f"name={name}"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise GridError(f"point {name}: " + (result.stderr.strip() or result.stdout.strip()))
        with open(os.path.join(folder, "case.yaml"), "w") as f:
            f.write(result.stdout)
        written.append((name, point))
    keys = list(grid)
    with open(os.path.join(out_dir, "points.csv"), "w") as f:
        f.write(",".join(["name"] + keys) + "\n")
        for name, point in written:
            values = dict(point)
            f.write(",".join([name] + [values.get(k, "") for k in keys]) + "\n")
    return written


def run_local(out_dir, names, jobs, ranks):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")

    def run(name):
        folder = os.path.join(out_dir, name)
        if os.path.exists(os.path.join(folder, "DONE")):
            return name, 0, 0.0, "skipped (DONE)"
        start = time.time()
        with open(os.path.join(folder, "stdout.txt"), "a") as out:
            # An interrupted coupled point continues from its checkpoint.
            where = (["--restart", folder] if os.path.exists(os.path.join(folder, "checkpoint.h5"))
                     else ["-o", folder])
            code = subprocess.call(["mpirun", "-n", str(ranks), tubebed_binary(), "run",
                                    os.path.join(folder, "case.yaml")] + where,
                                   stdout=out, stderr=subprocess.STDOUT, env=env)
        wall = time.time() - start
        if code == 0:
            with open(os.path.join(folder, "DONE"), "w") as f:
                f.write(f"{wall:.1f}\n")
        # Exit status 4: stopped on request after a checkpoint; the next call continues it.
        status = ("finished" if code == 0 else "stopped, continues on the next call" if code == 4
                  else f"FAILED (exit {code})")
        return name, code, wall, status

    failed = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for name, code, wall, status in pool.map(run, names):
            print(f"sweep: {name}: {status}" + (f" in {wall:.0f} s" if wall else ""), flush=True)
            failed += code != 0
    return failed


def submit_slurm(out_dir, names, ranks, sbatch_args):
    list_file = os.path.join(out_dir, "array.txt")
    with open(list_file, "w") as f:
        f.write("\n".join(names) + "\n")
    wrapper = os.path.join(out_dir, "array.sbatch")
    with open(wrapper, "w") as f:
        f.write("#!/usr/bin/env bash\n"
                "# One point of the sweep per array task (written by jobs/sweep.py).\n"
                "set -euo pipefail\n"
                f"name=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" '{os.path.abspath(list_file)}')\n"
                f"folder='{os.path.abspath(out_dir)}'/$name\n"
                "[[ -f $folder/DONE ]] && exit 0\n"
                f"bash '{os.path.join(ROOT, 'jobs/slurm/run-case.sbatch')}' "
                "\"$folder/case.yaml\" \"$folder\"\n"
                "touch \"$folder/DONE\"\n")
    command = ["sbatch", f"--array=0-{len(names) - 1}", "-n", str(ranks),
               "--job-name=tubebed-sweep", f"--output={os.path.abspath(out_dir)}/slurm-%A_%a.out"]
    command += sbatch_args.split() + [wrapper]
    print("sweep:", " ".join(command))
    return subprocess.call(command, cwd=ROOT)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base_case")
    parser.add_argument("grid")
    parser.add_argument("out_dir")
    parser.add_argument("--one-at-a-time", action="store_true",
                        help="the base plus one key changed at a time (default: every combination)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--local", action="store_true", help="run the points here")
    mode.add_argument("--slurm", action="store_true", help="submit one Slurm job array")
    parser.add_argument("-j", type=int, default=1, help="--local: points side by side")
    parser.add_argument("-n", type=int, default=2, help="ranks per point")
    parser.add_argument("--sbatch-args", default="", help="--slurm: extra sbatch arguments")
    args = parser.parse_args(argv)
    try:
        with open(args.grid) as f:
            grid = parse_grid(f.read())
        written = write_cases(args.base_case, grid, args.out_dir, args.one_at_a_time)
    except (GridError, OSError) as error:
        print(f"sweep: {args.grid}: {error}", file=sys.stderr)
        return 2
    names = [name for name, _ in written]
    print(f"sweep: {len(names)} cases in {args.out_dir} (points.csv lists them)")
    if args.local:
        return 1 if run_local(args.out_dir, names, args.j, args.n) else 0
    if args.slurm:
        return submit_slurm(args.out_dir, names, args.n, args.sbatch_args)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
