#!/usr/bin/env python3
"""Parameter sweeps: one validated case per point of a grid, run locally or as a Slurm array.

    jobs/sweep.py BASE_CASE GRID.yaml OUT_DIR [--one-at-a-time] [--from RUN_DIR]
                  [--local [-j N] [-n RANKS]] [--slurm [--sbatch-args "..."]]

GRID.yaml maps case keys (as for `tubebed --set`, e.g. fluid.inlet_velocity or
species[2].count) to lists of values:

    fluid.inlet_velocity: [0.137, 0.164]
    species[1].count:
      - 150
      - 250

A value may be a flow list or map ({core_cells: 4, radial_cells: 4}: an inline mesh.spec).
Linked keys: an entry whose key is several case keys joined by commas varies them together;
each of its values is a list with one value per key, in the keys' order (a stiffer contact
needs its own DEM step):

    "species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt":
      - [3.0e10, 7.1e9, 2.5e-6]
      - [3.0e9, 7.1e8, 6.25e-6]

Each entry is one axis of the grid. The points are every combination of the entries
(default; then no key may be in two entries) or, with --one-at-a-time, the base case plus
one entry changed at a time, in the file's order (a key may then be in several entries, e.g.
time.dem_dt alone and linked with the moduli, or the same key twice so that its costlier
values run later: the second `mesh.spec:` line is a second entry of the same axis, named as
if the two were one). Each point gets a folder OUT_DIR/<name>/ named from its values,
unique: `<last part of the key>=<value>` per entry, joined by `__`; a linked entry is named by
its first key whose values all differ along the entry (else `<first key>+<n>=<index>`); an
inline map by its items that differ between the entry's values (core_cells-4_radial_cells-4);
names that would coincide get the point's number appended. The folder holds case.yaml: the
base case resolved with the point's values by `tubebed check`, so it is validated,
self-contained and lists every key. OUT_DIR/points.csv lists the points: the name
and one column per case key (empty where the point keeps the base value).
--local runs them here, N at a time, each on RANKS ranks (skipping points whose folder holds
DONE: the sweep resumes where it stopped, and an interrupted point continues from its
checkpoint); --slurm submits one job array (one task a point)
through jobs/slurm/run-case.sbatch. Without either, the cases are only written.
--from RUN_DIR starts every point's flow from the settled bed of RUN_DIR (its settled.h5, as
`tubebed run --from`): the points then differ only in what acts after t = 0.
TUBEBED_BIN names the executable (default build/bin/tubebed of this checkout).
"""

import argparse
import concurrent.futures
import csv
import itertools
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class GridError(Exception):
    pass


KEY = re.compile(r"[A-Za-z_][\w.\[\]]*")
BRACKETS = {"[": "]", "{": "}"}


def split_items(text):
    """The items of a flow list's inside, split at the commas outside brackets and quotes."""
    items, depth, quote, start = [], [], None, 0
    for i, ch in enumerate(text):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in BRACKETS:
            depth.append(BRACKETS[ch])
        elif ch in "]}":
            if not depth or depth.pop() != ch:
                raise GridError(f"unbalanced '{ch}' in '{text}'")
        elif ch == "," and not depth:
            items.append(text[start:i].strip())
            start = i + 1
    if depth or quote:
        raise GridError(f"unclosed bracket or quote in '{text}'")
    items.append(text[start:].strip())
    return items


def parse_value_list(text, line_number):
    text = text.strip()
    if not (text.startswith("[") and text.endswith("]")):
        raise GridError(f"line {line_number}: expected a list [a, b, ...], got '{text}'")
    try:
        items = split_items(text[1:-1])
    except GridError as error:
        raise GridError(f"line {line_number}: {error}") from None
    if any(not item for item in items):
        raise GridError(f"line {line_number}: empty value in '{text}'")
    return items


def keys_of(entry):
    """The case keys of a grid entry: one, or several for linked keys ('a,b'); a repeated
    entry carries '@n' (n = 2, 3, ...) after them."""
    return [key.strip() for key in axis_of(entry).split(",")]


def axis_of(entry):
    """The entry without its repeat mark: entries of one axis share it."""
    return entry.split("@")[0]


def parse_key(text, line_number):
    key = text.strip()
    if len(key) >= 2 and key[0] == key[-1] and key[0] in "\"'":
        key = key[1:-1].strip()
    parts = keys_of(key)
    if not all(KEY.fullmatch(part) for part in parts):
        return None
    if len(set(parts)) != len(parts):
        raise GridError(f"line {line_number}: key '{key}' names a case key twice")
    return ",".join(parts)


def linked_values(entry, values):
    """The values of a linked entry as tuples of value texts, one per key, checked."""
    keys = keys_of(entry)
    out = []
    for value in values:
        if not (value.startswith("[") and value.endswith("]")):
            raise GridError(f"key '{entry}': value '{value}' is not a list of {len(keys)} "
                            f"values (one per key: {', '.join(keys)})")
        try:
            items = split_items(value[1:-1])
        except GridError as error:
            raise GridError(f"key '{entry}': value '{value}': {error}") from None
        count = len([item for item in items if item])
        if count != len(keys) or count != len(items):
            raise GridError(f"key '{entry}': value '{value}' has {count} "
                            f"value{'' if count == 1 else 's'}, expected {len(keys)} "
                            f"(one per key: {', '.join(keys)})")
        out.append(tuple(items))
    return out


def parse_grid(text):
    """The grid: {entry: [value, ...]} in file order, from the YAML subset above; an entry is a
    case key (values: texts) or linked keys 'a,b' (values: tuples of texts, one per key)."""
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
        entry = parse_key(key, number) if colon else None
        if entry is None:
            raise GridError(f"line {number}: expected 'key: [values]', got '{line}'")
        if entry in grid:  # a second entry of the same axis (--one-at-a-time only)
            repeat = 2
            while f"{entry}@{repeat}" in grid:
                repeat += 1
            entry = f"{entry}@{repeat}"
        grid[entry] = parse_value_list(rest, number) if rest.strip() else []
        current = None if rest.strip() else entry
    for entry, values in grid.items():
        if not values:
            raise GridError(f"key '{entry}' has no values")
        if len(keys_of(entry)) > 1:
            grid[entry] = linked_values(axis_of(entry), values)
    if not grid:
        raise GridError("the grid is empty")
    return grid


def settings_of(point):
    """A point's (case key, value text) pairs, linked entries expanded."""
    out = []
    for entry, value in point:
        keys = keys_of(entry)
        out.extend(zip(keys, value) if len(keys) > 1 else [(axis_of(entry), value)])
    return out


def points_of(grid, one_at_a_time):
    """Each point as a list of (entry, value)."""
    if not one_at_a_time:
        seen = {}
        for entry in grid:
            for key in keys_of(entry):
                if key in seen:
                    raise GridError(f"key '{key}' is in two entries ('{axis_of(seen[key])}' "
                                    f"and '{axis_of(entry)}'): allowed only with "
                                    f"--one-at-a-time")
                seen[key] = entry
        entries = list(grid)
        return [list(zip(entries, values)) for values in itertools.product(*grid.values())]
    points = [[]]  # the base case itself
    for entry, values in grid.items():
        points.extend([[(entry, value)] for value in values])
    return points


def map_items(value):
    """{a: 1, b: 2} as [('a', '1'), ('b', '2')], or None if value is not an inline map."""
    if not (value.startswith("{") and value.endswith("}")):
        return None
    items = []
    for item in split_items(value[1:-1]):
        key, _, text = item.partition(":")
        items.append((key.strip(), text.strip()))
    return items


def value_label(value, others):
    """A value for a point name; an inline map by its items that differ among `others`."""
    items = map_items(value)
    if items is None:
        return value
    maps = [dict(map_items(o) or []) for o in others]
    differing = [(k, v) for k, v in items if any(m.get(k) != v for m in maps)] or items
    return "_".join(f"{k}-{v}" for k, v in differing)


def name_of(point, grid=None):
    """The folder name of a point; `grid` (optional) lets linked entries and inline maps be
    named by what differs along their entry."""
    if not point:
        return "base"
    parts = []
    for entry, value in point:
        keys = keys_of(entry)
        # Named among all the values of its axis, repeated entries included.
        others = [v for e, values in (grid or {}).items() if axis_of(e) == axis_of(entry)
                  for v in values] or [value]
        if len(keys) > 1:
            index = others.index(value) if value in others else 0
            distinct = [k for k in range(len(keys)) if len({o[k] for o in others}) == len(others)]
            if grid is not None and not distinct:
                short, label = f"{keys[0].split('.')[-1]}+{len(keys) - 1}", str(index)
            else:
                k = distinct[0] if distinct else 0
                short = keys[k].split(".")[-1]
                label = value_label(value[k], [o[k] for o in others])
        else:
            short, label = axis_of(entry).split(".")[-1], value_label(value, others)
        part = re.sub(r"[^\w.+=-]", "_", f"{short}={label}")
        parts.append(part.replace("[", "").replace("]", ""))
    return "__".join(parts)


def tubebed_binary():
    return os.environ.get("TUBEBED_BIN", os.path.join(ROOT, "build", "bin", "tubebed"))


def write_cases(base_case, grid, out_dir, one_at_a_time):
    """Writes OUT_DIR/<name>/case.yaml per point (validated); returns [(name, point)]."""
    points = points_of(grid, one_at_a_time)
    names = [name_of(point, grid) for point in points]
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
        for key, value in settings_of(point):
            command += ["--set", f"{key}={value}"]
        command += ["--set", f"name={name}"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise GridError(f"point {name}: " + (result.stderr.strip() or result.stdout.strip()))
        with open(os.path.join(folder, "case.yaml"), "w") as f:
            f.write(result.stdout)
        written.append((name, point))
    keys = list(dict.fromkeys(key for entry in grid for key in keys_of(entry)))
    with open(os.path.join(out_dir, "points.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")  # quotes values holding commas (maps)
        writer.writerow(["name"] + keys)
        for name, point in written:
            values = dict(settings_of(point))
            writer.writerow([name] + [values.get(k, "") for k in keys])
    return written


def run_local(out_dir, names, jobs, ranks, settled_from=None):
    # No binding: each mpirun would bind its first rank to core 0, so points side by side
    # would share one core.
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1",
               OMPI_MCA_hwloc_base_binding_policy="none")

    def run(name):
        folder = os.path.join(out_dir, name)
        if os.path.exists(os.path.join(folder, "DONE")):
            return name, 0, 0.0, "skipped (DONE)"
        start = time.time()
        with open(os.path.join(folder, "stdout.txt"), "a") as out:
            # An interrupted point continues from its checkpoint.
            if os.path.exists(os.path.join(folder, "checkpoint.h5")):
                where = ["--restart", folder]
            else:
                where = ["-o", folder] + (["--from", os.path.abspath(settled_from)] if settled_from
                                          else [])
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


def submit_slurm(out_dir, names, ranks, sbatch_args, settled_from=None):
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
                + (f"export TUBEBED_FROM='{os.path.abspath(settled_from)}'\n" if settled_from
                   else "") +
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
    parser.add_argument("--from", dest="settled_from", metavar="RUN_DIR", default=None,
                        help="start every point from the settled bed of RUN_DIR (settled.h5)")
    args = parser.parse_args(argv)
    if args.settled_from and not os.path.isfile(os.path.join(args.settled_from, "settled.h5")):
        print(f"sweep: --from {args.settled_from}: no settled.h5 there (a coupled run's folder "
              "after its settling stage)", file=sys.stderr)
        return 2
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
        return 1 if run_local(args.out_dir, names, args.j, args.n, args.settled_from) else 0
    if args.slurm:
        return submit_slurm(args.out_dir, names, args.n, args.sbatch_args, args.settled_from)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
