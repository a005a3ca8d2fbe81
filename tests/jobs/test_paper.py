"""jobs/paper.sh's scheduling, with a stand-in for tubebed that only logs what it is asked to
run: the 0.137 m/s runs first, largest bed first, then the 0.164 m/s ones, each --from its
sibling's settled bed and started only once that bed exists; with -j N the last run to start
takes N × RANKS ranks; finished runs are skipped on the next call."""

import os
import subprocess
import textwrap

from test_sweep import ROOT

ORDER = ["IV-0.137", "III-0.137", "II-0.137", "I-0.137", "IV-0.164", "III-0.164", "II-0.164",
         "I-0.164", "I-0.164-novm"]

# check: accepted. run -o DIR [--from RUN]: logs its start (with the rank count mpirun gave
# it), settles (settled.h5, unless it starts from another run's bed) and ends, logging both.
STUB = textwrap.dedent("""\
    #!/usr/bin/env bash
    [[ $1 == check ]] && exit 0
    dir="" from=""
    while [[ $# -gt 0 ]]; do
      case "$1" in -o) dir=$2; shift ;; --from) from=$2; shift ;; esac
      shift
    done
    [[ ${OMPI_COMM_WORLD_RANK:-0} == 0 ]] || exit 0
    log() { echo "$(date +%s.%N) $1 $(basename "$dir") $2" >>"$STUB_LOG"; }
    log start "from=$(basename "${from:-none}") ranks=${OMPI_COMM_WORLD_SIZE:-1}"
    sleep 0.2
    [[ $(basename "$dir") != "${STUB_FAIL:-}" ]] || exit 3
    [[ -n $from ]] || { touch "$dir/settled.h5"; log settled; }
    sleep 0.2
    log end
    """)


def campaign(tmp_path, jobs, fail="", status=0):
    """paper.sh -j JOBS -n 1 --no-results with the stand-in (the run named `fail` stops with
    status 3 before it settles); its exit status must be `status`."""
    stub = tmp_path / "tubebed"
    stub.write_text(STUB)
    stub.chmod(0o755)
    log = tmp_path / "stub.log"
    env = dict(os.environ, TUBEBED_BIN=str(stub), STUB_LOG=str(log), STUB_FAIL=fail)
    out = tmp_path / "campaign"
    result = subprocess.run(["bash", "jobs/paper.sh", "-j", str(jobs), "-n", "1", "--out",
                             str(out), "--no-results"], cwd=ROOT, env=env, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == status, result.stdout + result.stderr
    events = [line.split() for line in log.read_text().splitlines()]
    return out, events, result.stdout + result.stderr


def starts(events):
    return [(e[2], dict(field.split("=") for field in e[3:])) for e in events if e[1] == "start"]


def test_order_sibling_beds_and_the_last_run_on_all_slots(tmp_path):
    out, events, stdout = campaign(tmp_path, 2)
    launched = [line.split()[2] for line in stdout.splitlines()
                if line.startswith("paper.sh: starting ")]
    assert launched == ORDER
    started = starts(events)
    assert sorted(name for name, _ in started) == sorted(ORDER)
    for name, fields in started:
        sibling = name.split("-0.164")[0] + "-0.137" if "-0.164" in name else "none"
        assert fields["from"] == sibling, name
        assert fields["ranks"] == ("2" if name == ORDER[-1] else "1"), name
    assert all((out / name / "DONE").exists() for name in ORDER)
    assert "I-0.164-novm is the last to start: 2 ranks" in stdout
    # Nothing left to run: the second call starts nothing.
    _, again, stdout = campaign(tmp_path, 2)
    assert again == events and stdout.count("already finished, skipped") == len(ORDER)


def test_a_run_from_a_sibling_waits_for_its_bed(tmp_path):
    # All nine at once: each 0.164 m/s run must wait until its sibling has settled.
    _, events, _ = campaign(tmp_path, 9)
    time = {(e[1], e[2]): float(e[0]) for e in events}
    for name in ORDER[4:]:
        sibling = name.split("-0.164")[0] + "-0.137"
        assert time[("start", name)] >= time[("settled", sibling)], name


def test_runs_from_a_failed_sibling_do_not_start(tmp_path):
    # I-0.137 fails before its bed settles: the two runs that would start from that bed say so
    # and do not run (no bed of their own: the campaign compares them on one bed); the others
    # finish, and the call's exit status says that something failed.
    out, events, output = campaign(tmp_path, 2, fail="I-0.137", status=1)
    started = {name for name, _ in starts(events)}
    assert started == set(ORDER) - {"I-0.164", "I-0.164-novm"}
    for name in ("I-0.164", "I-0.164-novm"):
        assert f"{name} not started: I-0.137 ended before its bed settled" in output
    assert (out / "I-0.137" / "FAILED").exists()
    case_one = {"I-0.137", "I-0.164", "I-0.164-novm"}
    assert all((out / name / "DONE").exists() == (name not in case_one) for name in ORDER)
