#!/usr/bin/env bash
# Command-line behaviour a user relies on: help texts, exit status 2 with a one-line message on
# bad input, check printing the resolved case, and the mesher writing a readable file.
set -uo pipefail
tubebed=$1 mesher=$2 source=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

expect_status() { # expected-status description command...
  local want=$1 what=$2; shift 2
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  [[ $got -eq $want ]] || fail "$what: exit status $got, expected $want ($(head -c 300 "$work/err"))"
}

expect_status 0 "tubebed --help" "$tubebed" --help
grep -q "usage:" "$work/out" || fail "--help prints no usage"
expect_status 0 "tubebed run --help" "$tubebed" run --help
grep -q -- "--restart" "$work/out" || fail "run --help does not list --restart"
expect_status 1 "no command" "$tubebed"
expect_status 1 "unknown command" "$tubebed" frobnicate

expect_status 0 "check demo" "$tubebed" check "$source/cases/demo.yaml"
grep -q "inlet_velocity" "$work/out" || fail "check does not print the resolved case"
grep -q "^# virtual mass: on" "$work/out" || fail "check does not list the physics"
grep -q "^# fluid step: [0-9.]* ms" "$work/out" || fail "check does not print the measured cost"
expect_status 0 "check --no-cost" "$tubebed" check --no-cost "$source/cases/demo.yaml" \
    --set physics.particles=false
grep -q "cost per step" "$work/out" && fail "check --no-cost measured anyway"
grep -q "^# warning: physics.particles is false" "$work/out" ||
    fail "check does not warn about the species of a fluid-only scene"

printf 'fluid:\n  densty: 1000\n' >"$work/typo.yaml"
expect_status 2 "unknown key" "$tubebed" check "$work/typo.yaml"
[[ $(wc -l <"$work/err") -eq 1 ]] || fail "unknown key: message is not one line: $(cat "$work/err")"
grep -q "did you mean" "$work/err" || fail "unknown key: no suggestion: $(cat "$work/err")"

expect_status 2 "missing case file" "$tubebed" check "$work/does-not-exist.yaml"
# What a run refuses before its first step, check refuses too: the paper's 1e-5 s DEM step at
# E = 300 GPa, and a fluid step that is no whole multiple of the DEM step.
expect_status 2 "DEM step too long" "$tubebed" check --no-cost "$source/cases/paper/II-0.137.yaml" \
  --set time.dem_dt=1.0e-5
grep -q "largest allowed step" "$work/err" || fail "check: no step limit in: $(cat "$work/err")"
expect_status 2 "fractional sub-steps" "$tubebed" check --no-cost "$source/cases/demo.yaml" \
  --set time.dem_dt=1.5e-5
grep -q "whole multiple" "$work/err" || fail "check: no sub-step message in: $(cat "$work/err")"
# time.dem_dt: auto: check prints the step it chose into a resolved case that reads back (tools
# such as jobs/sweep.py keep check's standard output as the case file).
expect_status 0 "automatic DEM step" "$tubebed" check --no-cost "$source/cases/paper/I-0.164.yaml" \
  --set time.dem_dt=auto --set dem.stiffness_scale=1.0e-3
grep -q "^  dem_dt: 1.8518518518518518e-05" "$work/out" ||
  fail "check: the automatic step is not 5e-4 s / 27 at moduli / 1000"
cp "$work/out" "$work/auto-resolved.yaml"
expect_status 0 "automatic DEM step read back" "$tubebed" check --no-cost "$work/auto-resolved.yaml"
expect_status 2 "bad --set value" "$tubebed" check "$source/cases/demo.yaml" --set fluid.density=-1
grep -q "fluid.density" "$work/err" || fail "bad --set: message does not name the key"

expect_status 0 "mesher" "$mesher" "$source/mesh/tube-4k.yaml" -o "$work/tube-4k.h5"
grep -q "non-orthogonality" "$work/out" || fail "mesher prints no quality figures"
[[ -s "$work/tube-4k.h5" ]] || fail "mesher wrote no file"
expect_status 2 "mesher bad spec" "$mesher" "$work/typo.yaml" -o "$work/x.h5"

# A case that names the mesh file just written runs like one that names the spec.
sed "s|^mesh:.*|mesh:|; /^  spec:/c\\  file: $work/tube-4k.h5" "$source/tests/cases/smoke-4k.yaml" >"$work/from-file.yaml"
expect_status 0 "selftest from a mesh file" "$tubebed" selftest "$work/from-file.yaml"
grep -q "scatter-add verified" "$work/out" || fail "selftest from a mesh file: $(tail -3 "$work/err")"

# A DEM-only run writes its run folder; a DEM step too long for the contact time is refused.
expect_status 0 "DEM-only run" "$tubebed" run "$source/tests/cases/pour-small.yaml" -o "$work/run-dem" --set time.end=0.002
[[ -s "$work/run-dem/case.yaml" && -s "$work/run-dem/log.txt" ]] || fail "run folder lacks case.yaml or log.txt"
# The automatic DEM step is a choice the run made: its log keeps it beside the resolved case.
expect_status 0 "DEM-only run, automatic step" "$tubebed" run "$source/tests/cases/pour-small.yaml" -o "$work/run-auto" \
  --set time.end=0.002 --set time.dem_dt=auto
grep -q "time.dem_dt = auto: " "$work/run-auto/log.txt" || fail "the automatic step is not in log.txt"
expect_status 2 "too long a DEM step" "$tubebed" run "$source/tests/cases/pour-small.yaml" -o "$work/run-dt" --set time.dem_dt=5e-5
grep -q "largest allowed step" "$work/err" || fail "too long a DEM step: no limit given: $(cat "$work/err")"

# The fluid's share of the virtual mass: big_particle's clip leaves cells at eps = 0.1, where it
# is 4.5 times the cell's fluid mass (C_vm (1 - eps)/eps, the feedback that made such beds
# oscillate); the diffusion model's densest cells stay near 0.4 (gain 0.75) and are not named.
short_coupled=(--set time.settle=0.002 --set time.end=0.001)
expect_status 0 "big_particle run" "$tubebed" run "$source/cases/demo.yaml" -o "$work/run-bp" \
  --set coupling.void_fraction=big_particle "${short_coupled[@]}"
grep -q "virtual mass: cell [0-9]* has eps = 0.1, .* 4.5 times" "$work/err" ||
  fail "big_particle: no virtual-mass feedback warning: $(head -c 300 "$work/err")"
expect_status 0 "diffusion run" "$tubebed" run "$source/cases/demo.yaml" -o "$work/run-diffusion" "${short_coupled[@]}"
! grep -q "virtual mass: cell" "$work/err" || fail "diffusion: a virtual-mass warning at eps ~ 0.4"

# A held species keeps the settling stage from ending before its release: at rest by the
# criterion from the first row (rest_velocity 1 m/s), the stage ends 0.1 s after the release.
expect_status 0 "held species" "$tubebed" run "$source/tests/cases/restart-small.yaml" -o "$work/run-held" \
  --set 'species[1].release_time=0.05' --set time.rest_velocity=1 --set time.end=0.005
rest=$(sed -n 's/^settling stage: at rest after \([0-9.e+-]*\) s.*/\1/p' "$work/run-held/log.txt")
awk -v t="$rest" 'BEGIN { exit !(t >= 0.15 - 1e-9 && t <= 0.155 + 1e-9) }' ||
  fail "held species: at rest after '$rest' s, not 0.15 s (release 0.05 s + 0.1 s)"

# A fault names the stage and its clock, and the DEM its own (from the insertion). With a guard
# of 1e-4 r the first landings trip it: in the settling stage, and in a flow stage started at
# the insertion with the full inflow at once, which also points to the inflow ramp.
expect_status 3 "fault in the settling stage" "$tubebed" run "$source/tests/cases/restart-small.yaml" \
  -o "$work/run-guard-settling" --set dem.overlap_guard_fraction=1e-4
grep -q "^error: settling stage, fluid step from t = [0-9.]* s: DEM stopped at DEM time [0-9.]* s (from the insertion): overlap beyond" "$work/err" ||
  fail "fault in the settling stage: $(head -c 300 "$work/err")"
grep -q "MPI_ABORT\|ORTE_ERROR" "$work/err" && fail "fault on one rank: MPI's abort noise in $(head -c 300 "$work/err")"
expect_status 3 "fault early in the flow stage" "$tubebed" run "$source/tests/cases/restart-small.yaml" \
  -o "$work/run-guard-flow" --set dem.overlap_guard_fraction=1e-4 --set time.settle=0 \
  --set coupling.inlet_ramp_time=0
grep -q "^error: flow stage, fluid step from t = [0-9.]* s: DEM stopped at DEM time" "$work/err" ||
  fail "fault in the flow stage: $(head -c 300 "$work/err")"
grep -q "coupling.inlet_ramp_time ramps it in" "$work/err" || fail "fault early in the flow stage: no advice on the inflow ramp"
# The beads the guard names come with the fluid they felt and the forces it gave them.
grep -q "^  fluid at particle [0-9]* over this step (sampled at its start, t = [0-9.e-]* s): eps [0-9.]*, u_f (.*) m/s, .* forces: drag (.*) N (beta [0-9.e-]* kg/s)" "$work/err" ||
  fail "fault in the flow stage: no fluid at the named particles in $(head -c 600 "$work/err")"

# --restart needs a checkpoint (the DEM-only run above ended at 0.002 s, before its first
# output.checkpoint_interval, and was not stopped: it wrote none), and --from a coupled case.
mkdir -p "$work/no-checkpoint"
expect_status 2 "restart without a checkpoint" "$tubebed" run "$source/cases/demo.yaml" --restart "$work/no-checkpoint"
grep -q "no checkpoint there" "$work/err" || fail "restart without a checkpoint: $(cat "$work/err")"
expect_status 2 "restart of a DEM-only run without a checkpoint" "$tubebed" run "$source/tests/cases/pour-small.yaml" --restart "$work/run-dem"
grep -q "run-dem/checkpoint.h5: no checkpoint there" "$work/err" || fail "restart of a DEM-only run: $(cat "$work/err")"
expect_status 2 "--from in a DEM-only run" "$tubebed" run "$source/tests/cases/pour-small.yaml" --from "$work/run-dem"
grep -q "from starts a coupled run's flow stage; this is a DEM-only run" "$work/err" || fail "--from in a DEM-only run: $(cat "$work/err")"
expect_status 2 "--from a folder without a settled bed" "$tubebed" run "$source/tests/cases/restart-small.yaml" \
  -o "$work/from-nothing" --from "$work/no-checkpoint"
grep -q "no-checkpoint/settled.h5: no settled bed there" "$work/err" || fail "--from without settled.h5: $(cat "$work/err")"
[[ ! -e "$work/from-nothing/case.yaml" ]] || fail "--from without settled.h5: the refused run wrote its case.yaml"

if [[ $failures -gt 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all command-line checks passed"
