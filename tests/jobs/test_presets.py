"""The presets of cases/presets/: each applies to every paper case through `base:`, the case
then passes `tubebed check` (what a run refuses before its first step, check refuses too), its
automatic DEM step is within the start-up check's limit in whole sub-steps of the fluid step,
and the preset's keys arrive in the resolved case while the bed and inflow stay the case's."""

import glob
import os
import subprocess

import pytest

from test_sweep import ROOT, hertz_step_limit, needs_tubebed
import sweep

PRESETS = sorted(glob.glob(os.path.join(ROOT, "cases", "presets", "*.yaml")))
PAPER = sorted(p for p in glob.glob(os.path.join(ROOT, "cases", "paper", "*.yaml"))
               if os.path.basename(p) != "base.yaml")


def test_there_are_presets_and_paper_cases():
    assert [os.path.basename(p) for p in PRESETS] == ["faithful.yaml", "fast.yaml"]
    assert len(PAPER) == 9


@needs_tubebed
@pytest.mark.parametrize("preset", PRESETS, ids=os.path.basename)
def test_preset_applies_to_every_paper_case(tmp_path, preset):
    from postproc import caseyaml
    with open(preset, encoding="utf-8") as handle:
        wanted = caseyaml.loads(handle.read())
    for paper in PAPER:
        name = os.path.basename(paper)[:-5]
        case_file = tmp_path / f"{name}.yaml"
        case_file.write_text(f"base: [{paper}, {preset}]\nname: {name}-preset\n")
        result = subprocess.run([sweep.tubebed_binary(), "check", "--no-cost", str(case_file)],
                                capture_output=True, text=True)
        assert result.returncode == 0, (name, result.stderr)
        own = caseyaml.loads(subprocess.run([sweep.tubebed_binary(), "check", "--no-cost", paper],
                                            capture_output=True, text=True, check=True).stdout)
        case = caseyaml.loads(result.stdout)
        limit, _ = hertz_step_limit(result.stdout)
        dem_dt, fluid_dt = case["time"]["dem_dt"], case["time"]["fluid_dt"]
        # hertz_step_limit reads the materials as given; the contact law scales them.
        scale = case["dem"]["stiffness_scale"]
        assert dem_dt <= limit * scale ** -0.4 * (1 + 1e-12), name
        ratio = fluid_dt / dem_dt
        assert abs(ratio - round(ratio)) <= 1e-6 * ratio, name
        # The preset's keys arrive; the case's bed and inflow are its own.
        assert fluid_dt == wanted["time"]["fluid_dt"]
        for section, keys in wanted.items():
            if section in ("mesh", "time"):
                continue  # merged into the spec; dem_dt resolved from auto (checked above)
            for key, value in keys.items():
                assert case[section][key] == value, (name, section, key)
        for key, value in wanted["mesh"]["spec"].items():
            assert case["mesh"]["spec"][key] == value, (name, key)
        assert case["fluid"]["inlet_velocity"] == own["fluid"]["inlet_velocity"], name
        assert [s["count"] for s in case["species"]] == [s["count"] for s in own["species"]]


@needs_tubebed
def test_presets_script_runs_each_preset_once_on_the_base(tmp_path):
    """jobs/speed-accuracy/presets.sh: one folder a preset with the base and the preset merged
    (validated by the real `tubebed check`), the run given that resolved case, DONE after a run
    that succeeds, skipped on the next call, and a failed run reported with exit status 1. The
    run itself is a stand-in that records its arguments (a real one takes minutes)."""
    real = sweep.tubebed_binary()
    log = tmp_path / "runs.txt"
    stand_in = tmp_path / "tubebed"
    stand_in.write_text(
        "#!/bin/bash\n"
        f'if [[ $1 == check ]]; then exec "{real}" "$@"; fi\n'
        f'echo "$*" >> "{log}"\n'
        '[[ -n "${FAIL_RUN:-}" ]] && exit 3\n'
        "exit 0\n")
    stand_in.chmod(0o755)
    script = os.path.join(ROOT, "jobs", "speed-accuracy", "presets.sh")
    base = os.path.join(ROOT, "jobs", "speed-accuracy", "paper-base.yaml")
    out = tmp_path / "sweep"
    env = dict(os.environ, TUBEBED_BIN=str(stand_in))

    def call(*presets, **extra):
        return subprocess.run(["bash", script, base, str(out), *presets], capture_output=True,
                              text=True, env=dict(env, **extra), timeout=300)

    first = call("fast")
    assert first.returncode == 0, first.stdout + first.stderr
    folder = out / "preset-fast"
    assert (folder / "DONE").exists()
    from postproc import caseyaml
    case = caseyaml.loads((folder / "case.yaml").read_text())
    assert case["name"] == "preset-fast"
    assert case["coupling"]["drag"] == "di_felice" and case["time"]["end"] == 15
    runs = log.read_text().splitlines()
    assert runs == [f"run {folder}/case.yaml -o {folder}"]
    again = call("fast")
    assert "preset-fast: skipped (DONE)" in again.stdout
    assert log.read_text().splitlines() == runs  # not run again
    failed = call("faithful", FAIL_RUN="1")
    assert failed.returncode == 1 and "preset-faithful: FAILED (exit 3" in failed.stderr
    assert not (out / "preset-faithful" / "DONE").exists()
    assert call("nonesuch").returncode == 2
