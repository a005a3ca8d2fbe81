"""Tests of jobs/sweep.py: the grid parser, the points and their names, the validated case
files (values checked in the resolved files), refusals that name the key, and a local run of
two tiny DEM-only points that resumes (finished points are skipped)."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "jobs"))
import sweep  # noqa: E402

DEMO = os.path.join(ROOT, "cases", "demo.yaml")
POUR = os.path.join(ROOT, "tests", "cases", "pour-small.yaml")
needs_tubebed = pytest.mark.skipif(not os.path.exists(sweep.tubebed_binary()),
                                   reason="no tubebed executable (set TUBEBED_BIN)")


def test_grid_forms_and_refusals():
    grid = sweep.parse_grid("# a comment\nfluid.inlet_velocity: [0.137, 0.164]\n"
                            "species[2].count:\n  - 10\n  - 20  # trailing comment\n")
    assert grid == {"fluid.inlet_velocity": ["0.137", "0.164"], "species[2].count": ["10", "20"]}
    for bad, fragment in [("a.b: 3\n", "expected a list"), ("a: []\n", "empty value"),
                          ("a: [1]\na: [2]\n", "given twice"), ("", "empty"),
                          ("a:\n", "no values"), ("  - 1\n", "under a key")]:
        with pytest.raises(sweep.GridError, match=fragment):
            sweep.parse_grid(bad)


def test_points_and_unique_names():
    grid = {"fluid.inlet_velocity": ["0.1", "0.2"], "species[2].count": ["10", "20", "30"]}
    full = sweep.points_of(grid, False)
    assert len(full) == 6
    names = [sweep.name_of(p) for p in full]
    assert len(set(names)) == 6
    assert "inlet_velocity=0.1__count=10" in names
    single = sweep.points_of(grid, True)
    assert len(single) == 1 + 2 + 3 and single[0] == []


@needs_tubebed
def test_cases_are_validated_and_hold_their_values(tmp_path):
    grid = {"fluid.inlet_velocity": ["0.1", "0.2"], "species[2].count": ["10", "20"]}
    written = sweep.write_cases(DEMO, grid, str(tmp_path), False)
    assert len(written) == 4
    for name, point in written:
        text = (tmp_path / name / "case.yaml").read_text()
        assert f'name: "{name}"' in text
        values = dict(point)
        assert f"inlet_velocity: {values['fluid.inlet_velocity']}  # m/s" in text
        # species[2] is the second 'count:' line of the resolved file
        counts = [line.split()[1] for line in text.splitlines() if line.strip().startswith("count:")]
        assert counts[1] == values["species[2].count"]
    assert (tmp_path / "points.csv").read_text().count("\n") == 5


@needs_tubebed
def test_bad_value_names_the_key(tmp_path):
    with pytest.raises(sweep.GridError, match=r"fluid\.density = -1"):
        sweep.write_cases(DEMO, {"fluid.density": ["-1"]}, str(tmp_path), False)


@needs_tubebed
def test_local_run_and_resume(tmp_path):
    grid = tmp_path / "grid.yaml"
    grid.write_text("dem.insertion_seed: [1, 2]\n")
    out = tmp_path / "sweep"
    command = [sys.executable, os.path.join(ROOT, "jobs", "sweep.py"), POUR, str(grid), str(out),
               "--local", "-j", "1", "-n", "1"]
    first = subprocess.run(command, capture_output=True, text=True)
    assert first.returncode == 0, first.stdout + first.stderr
    for name in ("insertion_seed=1", "insertion_seed=2"):
        assert (out / name / "DONE").exists()
        assert (out / name / "particles.h5").exists()
    again = subprocess.run(command, capture_output=True, text=True)
    assert again.returncode == 0 and again.stdout.count("skipped (DONE)") == 2, again.stdout
