"""postproc on synthetic runs with known answers: a prescribed inversion gives its t_inv,
straight-line paths their length, a regular packing its profiles and heights; every
subcommand runs from the command line and writes its figures and tables; z_top and z_int
agree with the simulator's C++ to the last bit."""

import argparse
import csv
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import synthetic
from postproc import bedheights, caseyaml, compare, geometry, runio
from conftest import ROOT


def run_cli(*args):
    result = subprocess.run([sys.executable, "-m", "postproc", *args], cwd=ROOT,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def read_csv(path):
    with open(path, encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


# ----------------------------------------------------------------------------- case files

def test_case_yaml_reads_the_resolved_case_and_the_committed_demo():
    case = caseyaml.loads(synthetic.case_yaml(counts=(150, 250), velocity=0.164))
    assert case["fluid"]["inlet_velocity"] == 0.164
    assert case["gravity"] == [0, 0, -9.81]
    assert [s["count"] for s in case["species"]] == [150, 250]
    assert case["mesh"]["spec"]["diameter"] == synthetic.D
    demo = caseyaml.load(os.path.join(ROOT, "cases", "demo.yaml"))
    assert demo["species"][0]["youngs_modulus"] == 300.0e6
    assert demo["output"]["directory"] == ""
    assert demo["mesh"]["spec"]["axial_layers"] == 34
    with pytest.raises(caseyaml.CaseYamlError):
        caseyaml.loads("a:\n  b: 1\n   c: 2\n")


# ------------------------------------------------------------------------- bed heights

def layered(count, kind, z0, step, radius):
    return (z0 + step * np.arange(count), np.full(count, radius), np.full(count, kind))


def test_bed_heights_of_a_known_packing():
    z2, r2, s2 = layered(10, 2, 0.0025, 0.001, 0.0024)
    z1, r1, s1 = layered(10, 1, 0.0155, 0.002, 0.003)
    z, r, s = np.concatenate([z2, z1]), np.concatenate([r2, r1]), np.concatenate([s2, s1])
    # 20 particles: one stray allowed, so the second highest top.
    assert bedheights.bed_top(z, r) == 0.0155 + 0.002 * 8 + 0.003
    # Sharp layers: midway between the facing centres (one rounding of the halving).
    assert bedheights.layer_interface(z, s) == pytest.approx((0.0115 + 0.0155) / 2, abs=1e-17)
    assert math.isnan(bedheights.layer_interface(z1, s1))
    assert math.isnan(bedheights.bed_top([], []))


def test_bed_heights_equal_the_simulators():
    tool = os.environ.get("TUBEBED_BED_HEIGHTS_TOOL")
    if not tool:
        pytest.skip("TUBEBED_BED_HEIGHTS_TOOL not set (ctest sets it to io_bed_heights_tool)")
    rng = np.random.default_rng(42)
    cases = []
    for n in (1, 2, 7, 150, 301, 1000):
        z = rng.uniform(0, 0.2, n)
        species = rng.integers(1, 4, n)  # species 3 is ignored by z_int
        radius = np.where(species == 1, 0.003, 0.0024)
        cases.append((z, radius, species))
    z = np.round(rng.uniform(0, 0.05, 200), 3)  # many equal heights: ties in the sort
    cases.append((z, np.full(200, 0.002), rng.integers(1, 3, 200)))
    for z, radius, species in cases:
        text = "".join(f"{a!r} {b!r} {int(c)}\n" for a, b, c in zip(z, radius, species))
        out = subprocess.run([tool], input=text, capture_output=True, text=True, check=True)
        top, interface = (float(v) for v in out.stdout.split())
        # The same IEEE operations in the same order: the same doubles, exactly.
        expected_top, expected_int = bedheights.bed_heights(z, radius, species)
        assert (top == expected_top) or (math.isnan(top) and math.isnan(expected_top))
        assert (interface == expected_int) or (math.isnan(interface) and math.isnan(expected_int))


# ---------------------------------------------------------------------------- geometry

def test_sphere_slices_are_exact():
    # A sphere of radius 1 at z = 0 cut at z = 0.5: the cap above has π h²(3r − h)/3, h = 0.5.
    cap = math.pi * 0.25 * (3 - 0.5) / 3
    volumes = geometry.slice_volumes(np.array([-2.0, 0.5, 2.0]), np.array([0.0]), np.array([1.0]))
    assert volumes[1, 0] == pytest.approx(cap, rel=1e-14)  # closed form vs closed form
    assert volumes.sum() == pytest.approx(4 * math.pi / 3, rel=1e-14)


def test_profiles_of_a_known_packing():
    # Layers of 4 spheres of radius r stacked every 2r: a slice [2rk, 2r(k+1)] holds exactly
    # the 4 spheres of layer k, so φ = 4 (4/3 π r³) / (A 2r) there; species 2 in layers 0-2.
    r, area = 0.0024, math.pi * synthetic.D ** 2 / 4
    layers = 6
    z = np.repeat(r + 2 * r * np.arange(layers), 4)
    species = np.where(z < 6 * r, 2, 1)
    edges = 2 * r * np.arange(layers + 1)
    phi = geometry.species_profiles(edges, z, np.full(z.size, r), species, area)
    full = 4 * (4 / 3) * math.pi * r ** 3 / (area * 2 * r)
    # The slice edges touch the spheres' poles: only round-off of the cap volumes.
    np.testing.assert_allclose(phi[2], [full] * 3 + [0] * 3, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(phi[1], [0] * 3 + [full] * 3, rtol=1e-12, atol=1e-15)


def test_hexahedron_volumes():
    cube = np.array([[0, 0, 0], [2, 0, 0], [2, 3, 0], [0, 3, 0], [0, 0, 5], [2, 0, 5], [2, 3, 5],
                     [0, 3, 5]], dtype=float)
    # 6 tetrahedra of exact small numbers: the volume to round-off.
    assert geometry.hexahedron_volumes(cube, np.arange(8)[None, :])[0] == pytest.approx(30.0,
                                                                                       rel=1e-14)


# -------------------------------------------------------------------------- run reading

def test_reader_sorts_rows_and_skips_the_snapshot_in_flight(inversion_run):
    particles = runio.read_particles(os.path.join(inversion_run["dir"], "particles.h5"))
    assert len(particles) == len(inversion_run["times"])  # the group without `time` skipped
    order = np.argsort(inversion_run["ids"])
    np.testing.assert_array_equal(particles.ids, inversion_run["ids"][order])
    # Copied data: exact.
    np.testing.assert_array_equal(particles.position, inversion_run["positions"][:, order])
    monitor_dir = os.path.join(inversion_run["dir"], "..", "monitor-only")
    os.makedirs(monitor_dir, exist_ok=True)
    synthetic.monitor_csv(monitor_dir, [0.0, 0.1], [1.0, 2.0])
    monitor = runio.read_monitor(os.path.join(monitor_dir, "monitor.csv"))
    assert monitor["pressure_drop"].tolist() == [1.0, 2.0]  # the cut-short row is left out


# ------------------------------------------------------------------ the subcommands

def test_inversion_time_of_a_prescribed_inversion(inversion_run):
    out = run_cli("inversion", inversion_run["dir"])
    assert "t_inv = 9 s" in out
    rows = {float(r["threshold"]): r for r in read_csv(
        os.path.join(inversion_run["dir"], "post", "inversion.csv"))}
    # The mean heights move linearly over the 10 s ramp: Ψ = t/10, so t_inv = 10 θ; the linear
    # interpolation between snapshots is exact up to round-off of the times.
    for theta in (0.8, 0.85, 0.9, 0.95):
        assert float(rows[theta]["t_inv_s"]) == pytest.approx(10 * theta, abs=1e-9)
    assert float(rows[0.9]["A"]) == pytest.approx(9.0 * 0.137 / 0.090, rel=1e-12)


def test_a_jammed_bed_does_not_invert(tmp_path):
    # A bed held by the wall as a plug: it rises by a bead's fraction, the lower layer a little
    # more than the upper (S = z̄₂ − z̄₁ grows by 0.4 mm), and species 1 stays on top.
    rng = np.random.default_rng(3)
    species = np.array([2] * 100 + [1] * 60, dtype=np.int32)
    radius = np.where(species == 1, 0.003, 0.0024)
    start = synthetic.deposit(radius, rng)
    times = np.round(np.arange(-0.5, 10.0 + 0.025, 0.05), 10)
    lift = np.where(species == 2, 0.0008, 0.0004)
    frac = np.clip(times / 1.0, 0.0, 1.0)
    positions = np.repeat(start[None], times.size, axis=0)
    positions[:, :, 2] += frac[:, None] * lift[None, :]
    text = synthetic.case_yaml(counts=(60, 100))
    (tmp_path / "case.yaml").write_text(text, encoding="utf-8")
    synthetic.write_particles(str(tmp_path / "particles.h5"), times,
                              np.arange(species.size, dtype=np.int64), species, radius,
                              positions, text, rng)
    out = run_cli("inversion", str(tmp_path))
    assert "no inversion" in out, out


def test_distances_of_straight_line_paths(inversion_run):
    start, final = inversion_run["start"], inversion_run["final"]
    straight = np.linalg.norm(final - start, axis=1)
    order = np.argsort(inversion_run["ids"])
    for until, fraction in ((None, 0.9), ("10", 1.0)):
        args = ["distances", inversion_run["dir"]] + (["--until", until] if until else [])
        run_cli(*args)
        rows = read_csv(os.path.join(inversion_run["dir"], "post", "distances.csv"))
        got = np.array([float(r["distance_m"]) for r in rows])
        # Collinear steps add up to the straight length: only round-off of 200 additions.
        np.testing.assert_allclose(got, fraction * straight[order], rtol=1e-10)
        summary = {int(r["species"]): r for r in read_csv(
            os.path.join(inversion_run["dir"], "post", "distances_summary.csv"))}
        for kind in (1, 2):
            expected = fraction * straight[inversion_run["species"] == kind]
            assert float(summary[kind]["mean_hmf"]) == pytest.approx(expected.mean() / 0.090,
                                                                     rel=1e-10)
            assert float(summary[kind]["std_m"]) == pytest.approx(expected.std(), rel=1e-8)


def test_heights_at_rest_and_after_the_inversion(inversion_run):
    run_cli("heights", inversion_run["dir"], "--after", "10")
    row = read_csv(os.path.join(inversion_run["dir"], "post", "heights_summary.csv"))[0]
    d = synthetic.D
    species, radius = inversion_run["species"], inversion_run["radius"]
    start, final, shift = inversion_run["start"], inversion_run["final"], inversion_run["shift"]
    # Order statistics of copied positions: exact.
    assert float(row["z_top_ini"]) == bedheights.bed_top(start[:, 2], radius) / d
    assert float(row["z_int_ini"]) == bedheights.layer_interface(start[:, 2], species) / d
    # After t = 10 s the bed only moves up and down as a whole by `shift`, which shifts every
    # order statistic: z(t) = z_final + shift(t) (round-off of one addition per sample).
    after = inversion_run["times"] >= 10 - 1e-12
    top = bedheights.bed_top(final[:, 2], radius) + shift[after]
    interface = bedheights.layer_interface(final[:, 2], species) + shift[after]
    assert float(row["z_top"]) == pytest.approx(top.mean() / d, rel=1e-12)
    assert float(row["sigma_ztop"]) == pytest.approx(top.std() / d, rel=1e-6)
    assert float(row["z_int"]) == pytest.approx(interface.mean() / d, rel=1e-12)
    assert float(row["sigma_zint"]) == pytest.approx(interface.std() / d, rel=1e-6)
    assert float(row["sigma_ztop"]) > 0.05  # the sway is seen (0.002 m amplitude / D)


def test_profiles_conserve_the_solid_volume(inversion_run):
    run_cli("profiles", inversion_run["dir"], "--times", "0,5", "--bin", "0.002")
    rows = read_csv(os.path.join(inversion_run["dir"], "post", "profiles.csv"))
    area = math.pi * synthetic.D ** 2 / 4
    for kind in (1, 2):
        expected = (4 / 3 * math.pi * inversion_run["radius"][inversion_run["species"] == kind] ** 3
                    ).sum()
        for t in ("0.000", "5.000"):
            column = f"phi{kind}_t{t}"
            total = sum(float(r[column]) for r in rows) * area * 0.002
            # Slices cover the whole bed: exact up to round-off of ~100 slice sums.
            assert total == pytest.approx(expected, rel=1e-10), column


def test_fields_cross_section_averages_and_pressure_drop(inversion_run, tmp_path):
    run_dir = str(tmp_path / "fields-run")
    synthetic.inversion_run(run_dir, ramp=4.0, end=6.0, dt=0.1)
    layer_z = synthetic.box_fields(run_dir, [0.0, 3.0, 6.0])
    synthetic.monitor_csv(run_dir, np.arange(0, 6, 0.1), np.full(60, 1100.0))
    out = run_cli("fields", run_dir)
    rows = read_csv(os.path.join(run_dir, "post", "fields_profiles.csv"))
    first = [r for r in rows if float(r["time_s"]) == 3.0]
    assert len(first) == len(layer_z)
    for r, z in zip(first, layer_z):
        # Uniform layers: the averages are the layer values (round-off of the volume weights).
        assert float(r["z_m"]) == pytest.approx(z, rel=1e-12)
        assert float(r["eps"]) == pytest.approx(0.4 + z, rel=1e-12)
        assert float(r["Uz_m_s"]) == pytest.approx(0.137 / (0.4 + z), rel=1e-12)
        assert float(r["p_Pa"]) == pytest.approx(1000 * (0.12 - z) + 300, rel=1e-12)
    assert "mean 1100 Pa" in out
    weight = (150 * math.pi * 0.006 ** 3 / 6 * 2690 + 150 * math.pi * 0.0048 ** 3 / 6 * 1760) \
        * 9.81 / (math.pi * synthetic.D ** 2 / 4)
    assert f"{weight:.4g} Pa" in out


def test_compare_against_the_experiment(inversion_run):
    out = run_cli("compare", inversion_run["dir"])
    rows = {r["quantity"]: r for r in read_csv(os.path.join(inversion_run["dir"], "post",
                                                            "compare.csv"))}
    assert rows["z_top_ini"]["case"] == "I" and float(rows["z_top_ini"]["reference"]) == 3.7
    for q, r in rows.items():
        sim, ref = float(r["simulated"]), float(r["reference"])
        assert float(r["relative_difference"]) == pytest.approx((sim - ref) / ref, rel=1e-12), q
    assert "compare.md" in out
    # The headline's mean after the inversion is that of z_top's and z_int's differences.
    with open(os.path.join(inversion_run["dir"], "post", "headline.md"), encoding="utf-8") as f:
        headline = f.read()
    mean = (float(rows["z_top"]["relative_difference"])
            + float(rows["z_int"]["relative_difference"])) / 2
    assert f"Heights after the inversion (z_top, z_int), 1 run(s): mean difference " \
        f"{100 * mean:+.1f} %" in headline


def test_compare_and_table_take_earlier_runs_from_their_records(inversion_run, tmp_path):
    """A campaign run in parts: the rows of runs finished earlier (their CSVs) join those of the
    runs given, a run given replaces its earlier rows, and the headline averages over all."""
    from postproc import common as postproc_common
    records, out = tmp_path / "records", tmp_path / "post"
    records.mkdir()
    run_cli("compare", inversion_run["dir"], "--out", str(out))
    name = read_csv(str(out / "compare.csv"))[0]["run"]  # compare names a run by its case
    folder = os.path.basename(inversion_run["dir"])  # table by its folder
    # The run itself as an earlier record with other values (to be replaced), and one more.
    postproc_common.write_csv(str(records / "compare.csv"),
                              ["run", "case", "U_m_s", "quantity", "simulated", "reference",
                               "relative_difference"],
                              [[name, "I", 0.137, "z_top", 99.0, 4.4, 21.5],
                               ["II-0.137", "II", 0.137, "z_top", 7.17, 6.7, 0.07],
                               ["II-0.137", "II", 0.137, "z_int", 3.3, 3.0, 0.1]])
    keys = ["z_top_ini", "z_int_ini", "z_top", "z_int", "sigma_ztop", "sigma_zint", "delta1",
            "sigma1", "delta2", "sigma2", "delta_ratio", "t_inv", "A", "wall_hours", "ranks"]
    postproc_common.write_csv(str(records / "table.csv"), ["run"] + keys + ["status"],
                              [[folder] + [99.0] * len(keys) + ["inverted"],
                               ["II-0.137"] + [1.0] * 11 + [9.11, 2.0, 1.0, 1.0, "inverted"]])
    run_cli("compare", inversion_run["dir"], "--out", str(out), "--earlier", str(records))
    rows = read_csv(str(out / "compare.csv"))
    assert [r["run"] for r in rows].count("II-0.137") == 2
    mine = [r for r in rows if r["run"] == name]
    assert len(mine) == len(compare.QUANTITIES) and all(float(r["simulated"]) != 99.0
                                                        for r in mine)
    after = [float(r["relative_difference"]) for r in rows if r["quantity"] in ("z_top", "z_int")]
    headline = (out / "headline.md").read_text()
    assert f"2 run(s): mean difference {100 * sum(after) / len(after):+.1f} %" in headline
    run_cli("table", inversion_run["dir"], "--out", str(out), "--earlier", str(records))
    table_rows = {r["run"]: r for r in read_csv(str(out / "table.csv"))}
    assert set(table_rows) == {folder, "II-0.137"}
    assert float(table_rows["II-0.137"]["t_inv"]) == 9.11 and \
        float(table_rows[folder]["t_inv"]) != 99.0
    assert "| II-0.137 | 1 |" in (out / "table.md").read_text()


def test_compare_headline_pairs_the_run_without_virtual_mass():
    table = [{"run": "I-0.164", "quantity": "z_top", "relative_difference": 0.1},
             {"run": "I-0.164", "quantity": "z_int", "relative_difference": -0.3},
             {"run": "I-0.164-novm", "quantity": "z_top", "relative_difference": 0.2}]
    text = compare.headline(table, {"I-0.164": 5.5, "I-0.164-novm": 6.0, "II-0.137": 9.0})
    assert "2 run(s): mean difference +0.0 %, largest -30.0 % (I-0.164 z_int)" in text
    assert "t_inv of I-0.164 5.50 s with it, 6.00 s without (I-0.164-novm): -0.50 s (-8.3 %)" \
        in text
    assert "II-0.137" not in text


def test_contact_network(tmp_path):
    run_dir = str(tmp_path / "contacts-run")
    info = synthetic.inversion_run(run_dir, ramp=4.0, end=6.0, dt=0.1, counts=(30, 40),
                                   contacts_every=10)
    out = run_cli("contacts", run_dir, "--times", "0.5,1.54")
    rows = read_csv(os.path.join(run_dir, "post", "contacts.csv"))
    # Lists every 10 snapshots from t = -0.5 s: 1.54 s is nearest the list of t = 1.5 s.
    for row, t in zip(rows, (0.5, 1.5)):
        step = int(np.argmin(np.abs(info["times"] - t)))
        expected = synthetic.contact_list(info["ids"], info["radius"], info["positions"][step])
        walls = expected["id_b"] < 0
        assert float(row["time_s"]) == pytest.approx(t, abs=1e-9)
        assert int(row["particle_contacts"]) == int((~walls).sum())
        assert int(row["wall_contacts"]) == int(walls.sum())
        # Copied forces: the statistics to round-off of one mean.
        assert float(row["max_force_N"]) == expected["force"].max()
        assert float(row["mean_force_N"]) == pytest.approx(expected["force"].mean(), rel=1e-12)
    assert "contacts.png" in out


def test_every_subcommand_and_the_report(inversion_run, tmp_path):
    run_dir = str(tmp_path / "report-run")
    synthetic.inversion_run(run_dir, ramp=4.0, end=7.0, dt=0.1, counts=(40, 60), contacts_every=10)
    synthetic.box_fields(run_dir, [0.0, 3.0, 6.0])
    out = run_cli("report", run_dir, "--hmf", "0.05")
    post = os.path.join(run_dir, "post")
    for name in ("heights", "inversion", "profiles", "snapshots", "contacts", "distances",
                 "trajectories", "fields", "compare"):
        assert os.path.getsize(os.path.join(post, name + ".png")) > 10000, name
    with open(os.path.join(post, "report.md"), encoding="utf-8") as handle:
        report = handle.read()
    for name in ("heights", "inversion", "profiles", "snapshots", "contacts", "distances",
                 "trajectories", "fields"):
        assert f"]({name}.png)" in report, name
    assert "](movie.gif)" in report or "(movie.mp4)" in report
    # 40 + 60 beads are none of the paper's beds: compare has no reference row, and says so.
    assert "report:" in out
    run_cli("trajectories", run_dir, "--ids", "5,8")
    run_cli("snapshots", run_dir, "--times", "0,2")


def test_movie_has_a_frame_per_snapshot(tmp_path):
    # 76 snapshots (t = -0.5..7 s every 0.1 s): all of them, or every 2nd and the last (39)
    # under --max-frames 40; GIF frames counted by Pillow (matplotlib's own dependency).
    from PIL import Image
    run_dir = str(tmp_path / "movie-run")
    synthetic.inversion_run(run_dir, ramp=4.0, end=7.0, dt=0.1, counts=(10, 10))
    for max_frames, expected in ((100, 76), (40, 39)):
        out = run_cli("movie", run_dir, "--format", "gif", "--max-frames", str(max_frames))
        assert f"{expected} frames of 76 snapshots" in out
        with Image.open(os.path.join(run_dir, "post", "movie.gif")) as gif:
            assert gif.n_frames == expected


# ----------------------------------------------------------------------------- stability

def test_stability_map_of_a_synthetic_study(tmp_path):
    from postproc import stability
    rows = [("dem_step", "E = 300 GPa", "dt/T_H", 0.02, "stable", "", "0.0019", "1.2", "e=0.499"),
            ("dem_step", "E = 300 GPa", "dt/T_H", 0.5, "silent", "", "", "0.9", "energy gained"),
            ("dem_step", "E = 300 GPa", "dt/T_H", 1.0, "detected", "overlap guard", "", "0.8",
             "DEM stopped"),
            ("fluid_courant", "upwind", "Courant U dt/dz", 0.05, "stable", "", "0", "3.1", "ref"),
            ("fluid_courant", "upwind", "Courant U dt/dz", 5, "stable", "", "0.05", "0.7", "dp"),
            ("void_fraction", "centroid", "cell/d", 0.5, "detected", "void fraction floor", "",
             "0.5", "floor | 0.1")]
    with open(tmp_path / "results.csv", "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(stability.COLUMNS)
        writer.writerows(rows)
    out = run_cli("stability", str(tmp_path))
    png = tmp_path / "stability.png"
    assert png.exists() and png.stat().st_size > 1000
    table = (tmp_path / "stability.md").read_text(encoding="utf-8")
    assert table in out
    lines = [line for line in table.splitlines()[2:] if line.startswith("| ")]
    assert len(lines) == len(rows)
    for row, line in zip(rows, lines):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert cells[:3] == list(row[:3]) and float(cells[3]) == row[3]
        assert cells[4:6] == [row[4], row[5]]
    assert "6 points: 3 stable, 2 detected, 1 silent" in out
    with pytest.raises(runio.RunError):
        stability.read_results(str(tmp_path / "absent.csv"))


# -------------------------------------------------------------------- speed against accuracy

def sweep_point(sweep_dir, name, rng_seed, ramp, cost, ranks, extra="", restart_at=None,
                done=True, cpu_share=None):
    """A finished point of a synthetic sweep: a case-I bed at 0.164 m/s inverting over `ramp`
    s (t_inv = 0.9 ramp), monitor rows every 0.5 s costing `cost` wall s per simulated s
    (+ 5 s of start-up; a restart at `restart_at` starts its clock again with 1 s of
    start-up), log.txt on `ranks` (one entry a run segment); with `cpu_share`, cpu_time grows by
    cpu_share · ranks · cost per simulated second (a shared machine). Returns the known answers."""
    folder = os.path.join(sweep_dir, name)
    text = synthetic.case_yaml(counts=(150, 150), velocity=0.164, name=name, extra=extra)
    info = synthetic.inversion_run(folder, ramp=ramp, end=8.0, dt=0.1, seed=rng_seed,
                                   velocity=0.164, case_text=text)
    times = np.arange(0.0, 8.0001, 0.5)
    wall = 5.0 + cost * times
    if restart_at is not None:
        wall = np.where(times > restart_at, 1.0 + cost * (times - restart_at), wall)
    cpu = None if cpu_share is None else 3.0 + cpu_share * ranks[-1] * (wall - 5.0)
    synthetic.monitor_csv(folder, times, np.full(times.size, 1000.0), wall_time=wall,
                          cpu_time=cpu)
    synthetic.log_txt(folder, ranks, name)
    if done:
        with open(os.path.join(folder, "DONE"), "w", encoding="utf-8") as handle:
            handle.write("1\n")
    t_inv = 0.9 * ramp
    window = info["times"] >= t_inv
    top = [bedheights.bed_top(info["positions"][k, :, 2], info["radius"])
           for k in np.flatnonzero(window)]
    interface = [bedheights.layer_interface(info["positions"][k, :, 2], info["species"])
                 for k in np.flatnonzero(window)]
    return {"t_inv": t_inv, "z_top": np.mean(top) / synthetic.D,
            "z_int": np.mean(interface) / synthetic.D}


def test_pareto_of_a_synthetic_sweep(tmp_path):
    sweep_dir = str(tmp_path / "sweep")
    os.makedirs(sweep_dir)
    with open(os.path.join(sweep_dir, "points.csv"), "w", encoding="utf-8") as handle:
        handle.write("name,coupling.bandwidth,dem.insertion_seed\nbase,,\nbandwidth=3,3,\n"
                     "bandwidth=1,1,\nvoid=big,,\ninsertion_seed=2,,2\ninsertion_seed=3,,3\n"
                     "slow,,\nnever,,\ninsertion_seed=1,,1\n")
    seed = "dem:\n  insertion_seed: {}\n"
    # Ramps chosen so that t_inv = 0.9 ramp falls between snapshots (0.1 s apart).
    known = {
        # Each process got half a core: the CPU cost is half the core cost.
        "base": (sweep_point(sweep_dir, "base", 11, 4.05, 100.0, [2], seed.format(1),
                             cpu_share=0.5), 100.0, 2),
        "insertion_seed=2": (sweep_point(sweep_dir, "insertion_seed=2", 12, 4.25, 104.0, [2],
                                         seed.format(2)), 104.0, 2),
        "insertion_seed=3": (sweep_point(sweep_dir, "insertion_seed=3", 13, 3.85, 96.0, [2],
                                         seed.format(3)), 96.0, 2),
        # The finest (the costliest): the default reference.
        "bandwidth=3": (sweep_point(sweep_dir, "bandwidth=3", 14, 4.15, 400.0, [2],
                                    "coupling:\n  bandwidth: 3\n"), 400.0, 2),
        # Cheap, and restarted once: the wall time of both segments is added up.
        "bandwidth=1": (sweep_point(sweep_dir, "bandwidth=1", 15, 5.05, 10.0, [1, 1],
                                    "coupling:\n  bandwidth: 1\n", restart_at=4.0),
                        (10.0 * 8 + 1.0) / 8, 1),
        # Dearer and worse in t_inv than bandwidth=1: off the front.
        "void=big": (sweep_point(sweep_dir, "void=big", 16, 5.95, 30.0, [1],
                                 'coupling:\n  void_fraction: "big_particle"\n'), 30.0, 1),
    }
    sweep_point(sweep_dir, "slow", 17, 4.0, 1.0, [1], done=False)  # running: no DONE
    # The base's case run again: the same bed, not a new realisation of the scatter.
    sweep_point(sweep_dir, "insertion_seed=1", 11, 4.05, 100.0, [2], seed.format(1))
    # A folder beside the grid's points (not in points.csv): compared with the base.
    beside = sweep_point(sweep_dir, "preset-x", 18, 4.45, 20.0, [1], "coupling:\n  bandwidth: 2\n")
    out = run_cli("pareto", sweep_dir)
    assert os.path.getsize(os.path.join(sweep_dir, "pareto.png")) > 10000
    assert os.path.getsize(os.path.join(sweep_dir, "pareto-axes.png")) > 10000  # one axis here
    table = open(os.path.join(sweep_dir, "pareto.md"), encoding="utf-8").read()
    assert table in out
    rows = {r["name"]: r for r in read_csv(os.path.join(sweep_dir, "pareto.csv"))}
    assert rows["slow"]["status"] == "unfinished" and rows["never"]["status"] == "not written"
    assert "| slow | unfinished |" in table and "| never | not written |" in table
    reference = known["bandwidth=3"][0]
    experiment = {"z_top": 5.8, "z_int": 3.2}  # Table 3, case I at 0.164 m/s
    for name, (answers, cost, ranks) in known.items():
        row = rows[name]
        assert row["status"] == "finished", name
        # wall_time grows by cost per simulated second: exact up to round-off.
        assert float(row["cost_s_per_s"]) == pytest.approx(cost, rel=1e-12), name
        assert float(row["core_cost_s_per_s"]) == pytest.approx(cost * ranks, rel=1e-12), name
        assert int(row["ranks"]) == ranks
        if name == "base":
            assert float(row["cpu_cost_s_per_s"]) == pytest.approx(0.5 * cost * ranks, rel=1e-12)
        else:  # no cpu_time column: runs of older versions
            assert row["cpu_cost_s_per_s"] == "nan", name
        # t_inv of a linear ramp to round-off; heights: means of order statistics.
        assert float(row["t_inv_s"]) == pytest.approx(answers["t_inv"], abs=1e-9), name
        for m in ("z_top", "z_int"):
            assert float(row[f"{m}_D"]) == pytest.approx(answers[m], rel=1e-12), (name, m)
            expected = (answers[m] - experiment[m]) / experiment[m]
            assert float(row[f"{m}_vs_experiment"]) == pytest.approx(expected, rel=1e-9)
        assert row["t_inv_vs_experiment"] == "nan"  # Table 3 has no t_inv
        vs_ref = [(answers[m] - reference[m]) / reference[m] for m in ("z_top", "z_int", "t_inv")]
        for m, expected in zip(("z_top", "z_int", "t_inv"), vs_ref):
            assert float(row[f"{m}_vs_reference"]) == pytest.approx(expected, rel=1e-9,
                                                                    abs=1e-12), (name, m)
        assert float(row["error_vs_reference"]) == pytest.approx(max(map(abs, vs_ref)),
                                                                 rel=1e-9, abs=1e-12)
        assert float(row["error_vs_experiment"]) == pytest.approx(max(
            abs(float(row["z_top_vs_experiment"])), abs(float(row["z_int_vs_experiment"]))))
    assert "Reference point: bandwidth=3." in table
    # Against the reference: the cheapest is on the front, the reference itself (error 0),
    # and void=big is beaten by bandwidth=1 (cheaper, and its t_inv alone is 5.355/3.735 − 1).
    front = {name for name, r in rows.items() if r["front_reference"] == "1"}
    assert {"bandwidth=1", "bandwidth=3"} <= front and "void=big" not in front
    assert float(rows["void=big"]["error_vs_reference"]) > float(rows["bandwidth=1"]
                                                                 ["error_vs_reference"])
    # The front is what no point beats in both: checked pairwise on the table's numbers.
    for panel in ("experiment", "reference"):
        finished = [r for r in rows.values() if r["status"] == "finished"]
        for r in finished:
            cost, error = float(r["cost_s_per_s"]), float(r[f"error_vs_{panel}"])
            beaten = any(float(o["cost_s_per_s"]) <= cost and float(o[f"error_vs_{panel}"]) <= error
                         and (float(o["cost_s_per_s"]) < cost or
                              float(o[f"error_vs_{panel}"]) < error) for o in finished)
            assert (r[f"front_{panel}"] == "1") == (not beaten), (panel, r["name"])
    # Seeds: base, insertion_seed=2 and =3 differ only in the seed: one group, sample σ.
    group = {r["name"] for r in rows.values() if r["scatter_group"]}
    assert group == {"base", "insertion_seed=2", "insertion_seed=3"}
    assert "insertion_seed=1: a repeat of base" in table
    members = [known[n][0] for n in ("base", "insertion_seed=2", "insertion_seed=3")]
    for m, label in (("t_inv", "t_inv (s)"), ("z_top", "z_top/D")):
        sigma = np.std([a[m] for a in members], ddof=1)
        assert f"σ {label} = {sigma:.3g}" in out, (m, out)
    assert "σ cost (s/s) = 4," in out  # 96, 100, 104
    # Per axis: coupling.bandwidth's points (and the base) against its costliest, bandwidth=3;
    # the folder beside the grid against the base; in D, s and the seed group's σ.
    sigma = {m: np.std([a[m] for a in members], ddof=1) for m in ("z_top", "z_int", "t_inv")}
    axis_rows = {tuple(c.strip() for c in line.strip("|").split("|")[:3]):
                 [c.strip() for c in line.strip("|").split("|")[3:]]
                 for line in table.split("Per axis:")[1].splitlines() if line.startswith("| ")}
    finest = known["bandwidth=3"][0]
    for (axis, name, against), answers, cost in (
            (("coupling.bandwidth", "bandwidth=1", "bandwidth=3"), known["bandwidth=1"][0],
             known["bandwidth=1"][1]),
            (("coupling.bandwidth", "base", "bandwidth=3"), known["base"][0], 100.0),
            (("(beside the grid)", "preset-x", "base"), beside, 20.0)):
        cells = axis_rows[(axis, name, against)]
        reference = finest if against == "bandwidth=3" else known["base"][0]
        assert float(cells[0]) == pytest.approx(cost / 100.0, rel=5e-3)  # printed to 3 figures
        for k, m in enumerate(("z_top", "z_int", "t_inv")):
            difference = answers[m] - reference[m]
            assert float(cells[1 + 2 * k]) == pytest.approx(difference, rel=5e-3, abs=1e-9)
            assert float(cells[2 + 2 * k]) == pytest.approx(difference / sigma[m], abs=0.051)
        within = all(abs(answers[m] - reference[m]) <= 2 * sigma[m] for m in ("z_top", "z_int"))
        assert cells[7] == ("yes" if within else "no")
    assert ("coupling.bandwidth", "bandwidth=3 *", "bandwidth=3") in axis_rows
    assert not any(name == "void=big" for _, name, _ in axis_rows)  # no keys: on no axis
    # Another reference point, and a table with a t_inv column.
    with open(tmp_path / "table.csv", "w", encoding="utf-8") as handle:
        handle.write("case,U,z_top,z_int,t_inv\nI,0.164,5.8,3.2,4.0\n")
    run_cli("pareto", sweep_dir, "--reference", "base", "--table", str(tmp_path / "table.csv"),
            "--out", str(tmp_path / "again"))
    rows = {r["name"]: r for r in read_csv(str(tmp_path / "again" / "pareto.csv"))}
    assert float(rows["base"]["error_vs_reference"]) == 0.0
    assert float(rows["bandwidth=1"]["t_inv_vs_reference"]) == pytest.approx(5.05 / 4.05 - 1,
                                                                             rel=1e-9)
    assert float(rows["base"]["t_inv_vs_experiment"]) == pytest.approx(3.645 / 4.0 - 1, rel=1e-9)


def test_pareto_of_a_sweep_without_a_finished_point(tmp_path):
    sweep_dir = tmp_path / "sweep"
    (sweep_dir / "base").mkdir(parents=True)
    (sweep_dir / "base" / "case.yaml").write_text(synthetic.case_yaml(), encoding="utf-8")
    (sweep_dir / "points.csv").write_text("name\nbase\n", encoding="utf-8")
    for target in (sweep_dir, tmp_path / "absent"):
        result = subprocess.run([sys.executable, "-m", "postproc", "pareto", str(target)],
                                cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert result.returncode == 2, result.stdout + result.stderr
        assert result.stderr.startswith("postproc pareto: ")
    assert "no finished point" in result.stderr or "not a folder" in result.stderr


def test_equilibrium_of_the_ergun_branch_is_the_textbook_fluidization_balance(tmp_path):
    """At a chosen ε ≤ 0.8 the superficial velocity that fluidizes the bed follows from Ergun's
    pressure drop equal to the buoyant weight per volume, a quadratic in U solved here in closed
    form; the drag law as the code writes it (β/V_p, plus the pressure gradient) must return that
    same ε. Bisection to 2^-80 of the bracket, so 1e-9 is round-off, not a fit."""
    from postproc import equilibrium
    d, rho_p, rho, mu = 6.0e-3, 3690.0, 1000.0, 1.0e-3
    for eps in (0.45, 0.6, 0.75):
        # 1.75 ρ (1-ε)/(ε³ d) U² + 150 μ (1-ε)²/(ε³ d²) U − (1-ε)(ρ_p − ρ) g = 0
        a = 1.75 * rho * (1 - eps) / (eps ** 3 * d)
        b = 150 * mu * (1 - eps) ** 2 / (eps ** 3 * d * d)
        c = -(1 - eps) * (rho_p - rho) * equilibrium.GRAVITY
        velocity = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
        found = equilibrium.equilibrium_eps(equilibrium.gidaspow, d, rho_p, velocity, rho, mu)
        assert found == pytest.approx(eps, abs=1e-9), (eps, velocity)
    # Heights: the layer holds its solid volume at 1 - ε, species 1 below species 2.
    run = equilibrium.paper_runs()[0]
    p = equilibrium.predict(run)["gidaspow"]
    area = math.pi * run["D"] ** 2 / 4
    solid1 = 150 * math.pi * 6.0e-3 ** 3 / 6
    assert p["z_int"] == pytest.approx(solid1 / (area * (1 - p["eps"][0])) / run["D"], rel=1e-12)
    out = run_cli("equilibrium", "--out", str(tmp_path))
    assert "| I-0.137 |" in out and "| IV-0.164 |" in out
    rows = read_csv(tmp_path / "equilibrium.csv")
    assert len(rows) == 8 and all(float(r["z_top_gidaspow"]) > float(r["z_int_gidaspow"])
                                  for r in rows)
    assert os.path.getsize(tmp_path / "equilibrium.png") > 10000


def test_equilibrium_sets_each_measured_layer_against_its_height_at_minimum_fluidization(
        tmp_path):
    """Species 1 fills the floor to z_int, species 2 z_int to z_top: over the paper's h_mf1 and
    h_mf2 of the same count, by hand for case I at 0.137 m/s (z_int 2.2 D, z_top 4.4 D; 150
    beads each: 64 and 30 mm). The law's layers take the same path: Gidaspow's h₁ is its
    z_int over h_mf1. The spread line names the runs at its two ends."""
    from postproc import equilibrium
    out = run_cli("equilibrium", "--out", str(tmp_path))
    rows = {r["run"]: r for r in read_csv(tmp_path / "equilibrium.csv")}
    first = rows["I-0.137"]
    assert float(first["layer1_measured"]) == pytest.approx(2.2 * 0.0254 / 0.064, rel=1e-12)
    assert float(first["layer2_measured"]) == pytest.approx(2.2 * 0.0254 / 0.030, rel=1e-12)
    assert float(first["layer1_gidaspow"]) == pytest.approx(
        float(first["z_int_gidaspow"]) * 0.0254 / 0.064, rel=1e-12)
    fourth = rows["IV-0.164"]  # 250 beads of each: 104 and 51 mm
    assert float(fourth["layer2_measured"]) == pytest.approx((10.3 - 5.9) * 0.0254 / 0.051,
                                                             rel=1e-12)
    # Case I's alumina at 0.137 m/s stands below its h_mf: the note says so, IV's does not.
    line = next(l for l in out.splitlines() if l.startswith("- Ū = 0.137 m/s, species 1"))
    assert "0.87 (I-0.137)" in line and "1.12 (IV-0.137)" in line and "below 1" in line
    low, high = 2.2 * 0.0254 / 0.064, 4.6 * 0.0254 / 0.104  # the best single value: the middle
    assert f"at least {(high - low) / (high + low) * 100:.1f} %" in line
    assert equilibrium.layer_expansions(equilibrium.paper_runs()[0], 2.0, 3.0) == pytest.approx(
        [2.0 * 0.0254 / 0.064, 1.0 * 0.0254 / 0.030])
    assert "### Each species' layer" in (tmp_path / "equilibrium.md").read_text(encoding="utf-8")


def test_support_tells_a_fluidized_bed_from_plugs_and_a_jam(tmp_path):
    """Three synthetic beds of the same 100 beads: an expanded bed moving at cm/s with the
    fluid carrying its weight exactly (Δp = W: Δp/W = 1 to round-off), the same bed cut in
    two by a 1.5 D gap (the longest empty stretch is the gap, to the 2 mm slices plus the
    beads' round ends), and the first bed at rest (jammed)."""
    rng = np.random.default_rng(3)
    species = np.array([1] * 40 + [2] * 60, dtype=np.int32)
    radius = np.where(species == 1, 0.003, 0.0024)
    ids = np.arange(100, dtype=np.int64)
    bed = synthetic.deposit(radius, rng)
    bed[:, 2] *= 1.2
    rho = np.where(species == 1, 3690.0, 2760.0)
    area = math.pi * synthetic.D ** 2 / 4
    weight = np.sum((rho - 1000.0) * 9.81 * 4 / 3 * math.pi * radius ** 3) / area
    times = np.arange(0.0, 4.0001, 0.1)
    gap = 1.5 * synthetic.D
    split = bed.copy()
    upper = split[:, 2] > np.median(split[:, 2])
    split[upper, 2] += gap
    moving = 0.02 * rng.standard_normal((len(times), 100, 3))
    answers = {}
    for name, positions, velocity in (("fluidized", bed, moving), ("plugs", split, moving),
                                      ("jammed", bed, np.zeros_like(moving))):
        run_dir = tmp_path / name
        os.makedirs(run_dir)
        text = synthetic.case_yaml(counts=(40, 60), name=name)
        (run_dir / "case.yaml").write_text(text, encoding="utf-8")
        synthetic.write_particles(str(run_dir / "particles.h5"), times, ids, species, radius,
                                  np.repeat(positions[None], len(times), axis=0), text, rng,
                                  velocity=velocity)
        synthetic.monitor_csv(str(run_dir), times, np.full(len(times), weight))
        answers[name] = str(run_dir)
    from postproc import support
    rows = {r["run"]: r for r in support.main(argparse.Namespace(
        run_dir=list(answers.values()), after=None, out=str(tmp_path / "out")))["rows"]}
    assert rows["fluidized"]["support"] == pytest.approx(1.0, rel=1e-9)
    assert [rows[n]["state"] for n in ("fluidized", "plugs", "jammed")] == \
        ["fluidized", "plugs", "jammed"]
    # The empty stretch: from the top of the lower half's highest bead to the bottom of the
    # upper half's lowest, give or take the 2 mm slices at both ends, and longer by the thin
    # caps of beads that fill less than 5 % of a slice (at most a few mm here).
    clear = (np.min(split[upper, 2] - radius[upper]) - np.max(split[~upper, 2] + radius[~upper]))
    assert clear / synthetic.D - 2 * support.SLICE / synthetic.D <= rows["plugs"]["gap"] <= \
        clear / synthetic.D + 0.25
    assert rows["fluidized"]["gap"] < 0.5
    assert rows["jammed"]["at_rest"] == 1.0 and rows["fluidized"]["at_rest"] < 0.1
    assert os.path.exists(tmp_path / "out" / "support.md")


def test_table_gathers_each_runs_figures(tmp_path):
    """The table's row holds what heights, distances and inversion give for the same run, and
    the cost of its monitor rows (two segments: the second's clock restarts) and last ranks."""
    from postproc import common as postproc_common, distances, heights, inversion, table
    run_dir = str(tmp_path / "run")
    synthetic.inversion_run(run_dir)
    times = np.arange(0.0, 20.01, 0.5)
    wall = np.concatenate([np.arange(21) * 2.0, np.arange(1, 21) * 2.0])  # restart at row 21
    synthetic.monitor_csv(run_dir, times, np.full(len(times), 1000.0), wall_time=wall)
    synthetic.log_txt(run_dir, [2, 4])
    row = table.row_of(run_dir)
    ctx = postproc_common.Context(argparse.Namespace(run_dir=run_dir, out=str(tmp_path),
                                                     flow_start=None, hmf=None))
    inv = inversion.analyse(ctx)
    assert row["t_inv"] == inv["t_inv"] and row["A"] == inv["A"]
    assert row["z_top"] == heights.analyse(ctx, inv["t_inv"])["summary"]["z_top"]
    travelled = distances.analyse(ctx)
    assert row["delta2"] == travelled["per_species"][2]["mean_hmf"]
    assert row["delta_ratio"] == travelled["ratio"]
    assert row["wall_hours"] == pytest.approx((20 * 2.0 + 2.0 + 19 * 2.0) / 3600, rel=1e-12)
    assert row["ranks"] == 4
    out = run_cli("table", run_dir, "--out", str(tmp_path))
    assert "table" in out and "| " + os.path.basename(run_dir) + " |" in \
        (tmp_path / "table.md").read_text()
    assert "tube's top" not in row["status"]


def test_table_flags_a_bed_held_against_the_tube_top(tmp_path):
    """Eight beads of 300 pinned against the top (0.45 m) after the inversion: more than the
    three strays z_top allows, so z_top is the tube's; the row says so and counts them."""
    from postproc import table
    run_dir = str(tmp_path / "run")
    synthetic.inversion_run(run_dir, pinned=8)
    synthetic.monitor_csv(run_dir, np.arange(0.0, 20.01, 0.5), np.full(41, 1000.0))
    row = table.row_of(run_dir)
    assert row["z_top"] == pytest.approx(0.45 / synthetic.D, rel=1e-9)
    assert "8 beads against the tube's top" in row["status"]
    assert "z_top is the tube's" in row["status"]
