"""Tests of jobs/settling-study/tabulate.py on synthetic settled beds with known answers: a
sharp interface (no bead misplaced) and one with three alumina beads sunk to the floor (three
misplaced); heights, their differences from the experiment and the layers' solid fractions
against values computed here from the deposited spheres."""

import math
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "tests", "postproc"))
sys.path.insert(0, os.path.join(ROOT, "jobs", "settling-study"))
import synthetic  # noqa: E402
import tabulate  # noqa: E402
from postproc import bedheights  # noqa: E402


def settled_bed(folder, sunk=0, seed=3):
    """Case I's bed (150 + 150) deposited aluminum first; `sunk` alumina beads moved to the
    floor. One snapshot at t = 0, the flow stage's first."""
    rng = np.random.default_rng(seed)
    species = np.array([2] * 150 + [1] * 150, dtype=np.int32)
    radius = np.where(species == 1, 0.003, 0.0024)
    position = synthetic.deposit(radius, rng)
    alumina = np.flatnonzero(species == 1)
    position[alumina[:sunk], 2] = 0.003
    os.makedirs(folder)
    text = synthetic.case_yaml()
    with open(os.path.join(folder, "case.yaml"), "w", encoding="utf-8") as handle:
        handle.write(text)
    synthetic.write_particles(os.path.join(folder, "particles.h5"), np.array([0.0]),
                              np.arange(300, dtype=np.int64), species, radius, position[None],
                              text, rng)
    open(os.path.join(folder, "DONE"), "w").close()
    return species, radius, position


def test_rows_against_the_deposited_beds(tmp_path):
    beds = {"I-sharp": settled_bed(str(tmp_path / "I-sharp")),
            "I-sunk": settled_bed(str(tmp_path / "I-sunk"), sunk=3)}
    os.makedirs(tmp_path / "unfinished")  # no DONE: not tabulated
    reference = {"I": (3.7, 1.2)}
    area = math.pi * synthetic.D ** 2 / 4
    for name, (species, radius, position) in beds.items():
        row = tabulate.row(str(tmp_path / name), reference)
        z_top, z_int = bedheights.bed_heights(position[:, 2], radius, species)
        assert row["bed"] == "I"
        assert row["misplaced"] == (3 if name == "I-sunk" else 0)
        assert math.isclose(row["z_top"], z_top / synthetic.D, rel_tol=1e-12)
        assert math.isclose(row["z_int"], z_int / synthetic.D, rel_tol=1e-12)
        assert math.isclose(row["d_top"], z_top / synthetic.D / 3.7 - 1, rel_tol=1e-12)
        volume_1 = 150 * 4 / 3 * math.pi * 0.003 ** 3
        volume_2 = 150 * 4 / 3 * math.pi * 0.0024 ** 3
        assert math.isclose(row["fraction_2"], volume_2 / (area * z_int), rel_tol=1e-12)
        assert math.isclose(row["fraction_1"], volume_1 / (area * (z_top - z_int)), rel_tol=1e-12)
    # The whole table: one row per finished point, in name order.
    table = subprocess.run([sys.executable, os.path.join(ROOT, "jobs", "settling-study",
                                                         "tabulate.py"), str(tmp_path)],
                           capture_output=True, text=True, check=True).stdout
    rows = [line for line in table.splitlines() if line.startswith("| I-")]
    assert [r.split("|")[1].strip() for r in rows] == ["I-sharp", "I-sunk"]
    assert "| 3 |" in rows[1] and "| 0 |" in rows[0]
