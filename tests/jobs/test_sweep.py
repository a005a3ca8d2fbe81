"""Tests of jobs/sweep.py: the grid parser (linked keys and inline maps included), the points
and their names, the validated case files (values checked in the resolved files), refusals
that name the key, a local run of two tiny DEM-only points that resumes (finished points are
skipped), and the speed-accuracy grid (every point within the DEM step limit)."""

import csv
import math
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "jobs"))
sys.path.insert(0, ROOT)  # postproc.caseyaml reads the resolved cases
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
                          ("", "empty"),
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


# ------------------------------------------------------------------------------ linked keys

LINKED = "species[1].youngs_modulus,species[2].youngs_modulus,time.dem_dt"


def test_linked_keys_forms_and_refusals():
    grid = sweep.parse_grid(f'"{LINKED}": [[3.0e11, 7.1e10, 1.0e-6], [3.0e10, 7.1e9, 2.5e-6]]\n'
                            "mesh.spec:\n"
                            "  - {diameter: 0.0254, core_cells: 4, radial_cells: 4}\n"
                            "  - {diameter: 0.0254, core_cells: 6, radial_cells: 6}\n"
                            "species[1].count,species[2].count:\n  - [10, 20]\n  - [30, 40]\n")
    assert grid[LINKED] == [("3.0e11", "7.1e10", "1.0e-6"), ("3.0e10", "7.1e9", "2.5e-6")]
    assert grid["mesh.spec"][0] == "{diameter: 0.0254, core_cells: 4, radial_cells: 4}"
    assert grid["species[1].count,species[2].count"] == [("10", "20"), ("30", "40")]
    for bad, fragment in [
            (f'"{LINKED}": [[3.0e11, 7.1e10], [3.0e10, 7.1e9, 2.5e-6]]\n',
             r"key 'species\[1\]\.youngs_modulus,.*': value '\[3\.0e11, 7\.1e10\]' has 2 values, "
             r"expected 3"),
            ('"a.b,c.d": [1, 2]\n', r"key 'a\.b,c\.d': value '1' is not a list of 2 values"),
            ('"a.b,c.d":\n  - [1, 2]\n  - 3\n', r"key 'a\.b,c\.d': value '3' is not a list"),
            ('"a.b,a.b": [[1, 2]]\n', "names a case key twice"),
            ('"a.b,": [[1, 2]]\n', "expected 'key"),
            ("a.b: [{x: 1, y: 2]\n", "unclosed")]:
        with pytest.raises(sweep.GridError, match=fragment):
            sweep.parse_grid(bad)


def test_linked_keys_are_one_axis_with_readable_unique_names():
    grid = {LINKED: [("3.0e11", "7.1e10", "1.0e-6"), ("3.0e10", "7.1e9", "2.5e-6")],
            "fluid.inlet_velocity": ["0.1", "0.2", "0.3"]}
    full = sweep.points_of(grid, False)
    assert len(full) == 2 * 3  # the linked entry is one axis
    names = [sweep.name_of(p, grid) for p in full]
    assert len(set(names)) == 6
    assert "youngs_modulus=3.0e10__inlet_velocity=0.2" in names
    assert sweep.settings_of(full[-1]) == [("species[1].youngs_modulus", "3.0e10"),
                                           ("species[2].youngs_modulus", "7.1e9"),
                                           ("time.dem_dt", "2.5e-6"),
                                           ("fluid.inlet_velocity", "0.3")]
    single = sweep.points_of(grid, True)
    assert len(single) == 1 + 2 + 3
    # No key's values all differ: the entry is named by its index.
    same = {"a.b,c.d": [("1", "2"), ("1", "2")]}
    assert [sweep.name_of(p, same) for p in sweep.points_of(same, True)[1:]] == ["b+1=0", "b+1=0"]
    # Inline maps: named by the items that differ between the entry's values.
    meshes = {"mesh.spec": ["{diameter: 0.0254, core_cells: 4}",
                            "{diameter: 0.0254, core_cells: 6}"]}
    assert [sweep.name_of(p, meshes) for p in sweep.points_of(meshes, True)] == [
        "base", "spec=core_cells-4", "spec=core_cells-6"]
    # A key in two entries: one at a time only.
    overlap = dict(grid, **{"time.dem_dt": ["5e-7"]})
    assert len(sweep.points_of(overlap, True)) == 1 + 2 + 3 + 1
    with pytest.raises(sweep.GridError, match=r"key 'time\.dem_dt' is in two entries"):
        sweep.points_of(overlap, False)
    # The same key twice: one axis in two entries, run in the file's order, named as one entry.
    text = ("mesh.spec:\n  - {diameter: 0.0254, core_cells: 4}\nfluid.inlet_velocity: [0.1]\n"
            "mesh.spec:\n  - {diameter: 0.0254, core_cells: 6}\n")
    split = sweep.parse_grid(text)
    assert [sweep.name_of(p, split) for p in sweep.points_of(split, True)] == [
        "base", "spec=core_cells-4", "inlet_velocity=0.1", "spec=core_cells-6"]
    assert sweep.settings_of(sweep.points_of(split, True)[3]) == [
        ("mesh.spec", "{diameter: 0.0254, core_cells: 6}")]
    with pytest.raises(sweep.GridError, match=r"key 'mesh\.spec' is in two entries"):
        sweep.points_of(split, False)


@needs_tubebed
def test_linked_cases_hold_every_linked_value(tmp_path):
    grid = sweep.parse_grid(f'"{LINKED}": [[3.0e+10, 7.1e+09, 2.5e-06], '
                            "[3.0e+09, 7.1e+08, 6.25e-06]]\n"
                            "time.dem_dt: [5.0e-07]\n"
                            "mesh.spec: [{diameter: 0.0254, length: 0.45, core_cells: 4, "
                            "radial_cells: 4, axial_layers: 100}]\n")
    written = sweep.write_cases(DEMO, grid, str(tmp_path), True)
    names = [name for name, _ in written]
    assert names == ["base", "youngs_modulus=3.0e+10", "youngs_modulus=3.0e+09", "dem_dt=5.0e-07",
                     "spec=diameter-0.0254_length-0.45_core_cells-4_radial_cells-4_"
                     "axial_layers-100"]
    text = (tmp_path / "youngs_modulus=3.0e+09" / "case.yaml").read_text()
    moduli = [line.split()[1] for line in text.splitlines() if "youngs_modulus:" in line]
    assert moduli == ["3.0e+09", "7.1e+08"]
    assert "dem_dt: 6.25e-06  # s" in text
    mesh = (tmp_path / names[-1] / "case.yaml").read_text()
    assert "    core_cells: 4\n    radial_cells: 4\n" in mesh
    with open(tmp_path / "points.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["name", "species[1].youngs_modulus", "species[2].youngs_modulus",
                             "time.dem_dt", "mesh.spec"]
    assert rows[2]["time.dem_dt"] == "6.25e-06" and rows[3]["time.dem_dt"] == "5.0e-07"
    assert rows[4]["mesh.spec"].startswith("{diameter: 0.0254,")  # a map: quoted, one cell
    assert rows[0]["time.dem_dt"] == ""


@needs_tubebed
def test_bad_linked_value_names_the_point(tmp_path):
    grid = sweep.parse_grid('"fluid.density,fluid.viscosity": [[1000, 1.0e-3], [-1, 1.0e-3]]\n')
    with pytest.raises(sweep.GridError, match=r"fluid\.density = -1"):
        sweep.write_cases(DEMO, grid, str(tmp_path), False)


# ------------------------------------------------------------------- the speed-accuracy grid

SPEED_ACCURACY = os.path.join(ROOT, "jobs", "speed-accuracy", "grid.yaml")
SPEED_ACCURACY_BASE = os.path.join(ROOT, "jobs", "speed-accuracy", "paper-base.yaml")


def hertz_step_limit(case_text):
    """The largest DEM step the run's start-up check allows (src/dem/timestep.cpp): the
    case's time_step_fraction of the shortest Hertz time at dem.max_impact_speed over every
    pair of species and species-wall (walls of the species' own material)."""
    from postproc import caseyaml
    case = caseyaml.loads(case_text)
    speed, fraction = case["dem"]["max_impact_speed"], case["dem"]["time_step_fraction"]
    species = [(s["density"] * math.pi * s["diameter"] ** 3 / 6, s["diameter"] / 2,
                s["youngs_modulus"], s["poisson_ratio"]) for s in case["species"]]

    def hertz(m, r, y):
        return 2.87 * (m * m / (r * y * y * speed)) ** 0.2

    times = []
    for i, (ma, ra, ya, na) in enumerate(species):
        for mb, rb, yb, nb in species[i:]:
            y = 1 / ((1 - na ** 2) / ya + (1 - nb ** 2) / yb)
            times.append(hertz(ma * mb / (ma + mb), ra * rb / (ra + rb), y))
        times.append(hertz(ma, ra, 1 / (2 * (1 - na ** 2) / ya)))
    return fraction * min(times), case


@needs_tubebed
@pytest.mark.parametrize("base,grid_file", [
    (SPEED_ACCURACY_BASE, SPEED_ACCURACY),
    (os.path.join(ROOT, "jobs", "speed-accuracy", "preview-base.yaml"),
     os.path.join(ROOT, "jobs", "speed-accuracy", "preview-grid.yaml"))])
def test_speed_accuracy_grid_is_runnable(tmp_path, base, grid_file):
    with open(grid_file) as handle:
        grid = sweep.parse_grid(handle.read())
    written = sweep.write_cases(base, grid, str(tmp_path), True)
    names = [name for name, _ in written]
    assert len(names) == len(set(names)) == 1 + sum(len(v) for v in grid.values())
    for name in names:
        limit, case = hertz_step_limit((tmp_path / name / "case.yaml").read_text())
        dem_dt, fluid_dt = case["time"]["dem_dt"], case["time"]["fluid_dt"]
        # What a run's start refuses (check refuses it too; here from the grid's own numbers):
        # the Hertz limit and a whole number of DEM sub-steps (coupled_run.cpp: 1e-6 relative).
        assert dem_dt <= limit, name
        ratio = fluid_dt / dem_dt
        assert abs(ratio - round(ratio)) <= 1e-6 * ratio, name


# ---------------------------------------------------------------------- from a settled bed

def test_from_without_a_settled_bed_is_refused(tmp_path):
    grid = tmp_path / "grid.yaml"
    grid.write_text("dem.insertion_seed: [1, 2]\n")
    result = subprocess.run([sys.executable, os.path.join(ROOT, "jobs", "sweep.py"), POUR,
                             str(grid), str(tmp_path / "out"), "--from", str(tmp_path)],
                            capture_output=True, text=True)
    assert result.returncode == 2 and "no settled.h5" in result.stderr, result.stderr
    assert not (tmp_path / "out").exists()


@needs_tubebed
def test_from_reaches_every_array_task(tmp_path):
    """--slurm --from: the array's wrapper hands the settled bed to run-case.sbatch (which
    passes it to tubebed run --from); sbatch is a stand-in that records its arguments."""
    settled = tmp_path / "settled-run"
    settled.mkdir()
    (settled / "settled.h5").write_bytes(b"")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "sbatch").write_text(f"#!/bin/sh\necho \"$@\" > '{tmp_path}/sbatch-args'\n")
    (bin_dir / "sbatch").chmod(0o755)
    grid = tmp_path / "grid.yaml"
    grid.write_text("dem.insertion_seed: [1, 2]\n")
    out = tmp_path / "out"
    env = dict(os.environ, PATH=f"{bin_dir}:{os.environ['PATH']}")
    result = subprocess.run([sys.executable, os.path.join(ROOT, "jobs", "sweep.py"), POUR,
                             str(grid), str(out), "--slurm", "--from", str(settled)],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "--array=0-1" in (tmp_path / "sbatch-args").read_text()
    wrapper = (out / "array.sbatch").read_text()
    assert f"export TUBEBED_FROM='{settled}'" in wrapper
    sbatch_script = open(os.path.join(ROOT, "jobs", "slurm", "run-case.sbatch")).read()
    assert '--from "$TUBEBED_FROM"' in sbatch_script


@needs_tubebed
def test_expansion_study_grid_is_valid(tmp_path):
    """Every point of jobs/expansion-study/grid.yaml resolves (tubebed check) from its base."""
    study = os.path.join(ROOT, "jobs", "expansion-study")
    with open(os.path.join(study, "grid.yaml")) as handle:
        grid = sweep.parse_grid(handle.read())
    written = sweep.write_cases(os.path.join(study, "I-0.137-preview.yaml"), grid, str(tmp_path),
                                True)
    assert len(written) == 1 + sum(len(v) for v in grid.values())
    text = (tmp_path / "void_fraction=big_particle" / "case.yaml").read_text()
    assert 'void_fraction: "big_particle"' in text and "end: 8" in text
