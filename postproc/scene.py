"""What the reference scene (Cúñez & Franklin 2020) fixes and the
run-independent choices the subcommands share: the paper's case names and bed heights at
minimum fluidization, the defaults for times and thresholds."""

import csv
import math
import os

import numpy as np

# Species counts (species 1, species 2) → the paper's case name and whole-bed h_mf (m).
CASES = {
    (150, 150): ("I", 0.090),
    (150, 250): ("II", 0.112),
    (250, 150): ("III", 0.129),
    (250, 250): ("IV", 0.151),
}
# Each species' layer alone at minimum fluidization (m), by species (1 alumina, 2 aluminum) and
# bead count: the paper's measured h_mf1 and h_mf2.
LAYER_HMF = {(1, 150): 0.064, (1, 250): 0.104, (2, 150): 0.030, (2, 250): 0.051}
REFERENCE_TABLE = os.path.join(os.path.dirname(__file__), "reference", "cunez2020_table3.csv")


def case_name(counts):
    entry = CASES.get(tuple(counts[:2])) if len(counts) >= 2 else None
    return entry[0] if entry else None


def paper_hmf(counts):
    entry = CASES.get(tuple(counts[:2])) if len(counts) >= 2 else None
    return entry[1] if entry else None


def read_reference(path=REFERENCE_TABLE):
    """Rows of a reference table: dicts with 'case', 'U' and the heights over D."""
    with open(path, encoding="utf-8") as handle:
        rows = [r for r in csv.DictReader(line for line in handle if not line.startswith("#"))]
    for r in rows:
        for key in r:
            if key != "case":
                r[key] = float(r[key])
    return rows


def default_times(start, end, every=3.0, fewest=3, short_run_frames=7):
    """start, start + every, ... up to end (the paper's profiles every 3 s); a run too short
    for `fewest` such times (a pour, a test run) gets `short_run_frames` evenly spaced times."""
    if not math.isfinite(start) or not math.isfinite(end) or end < start:
        return []
    count = int(math.floor((end - start) / every + 1e-9)) + 1
    if count < fewest and end > start:
        step = (end - start) / (short_run_frames - 1)
        return [start + step * k for k in range(short_run_frames)]
    return [start + every * k for k in range(count)]


def parse_times(text):
    return [float(t) for t in text.split(",") if t.strip()]


def sequential_std(values):
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(values.std()) if values.size else math.nan
