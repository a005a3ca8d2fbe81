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
