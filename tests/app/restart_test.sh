#!/usr/bin/env bash
# Checkpoint and restart of a coupled run (tests/cases/restart-small.yaml):
#  1. a run restarted from its halfway checkpoint ends bitwise identical to the uninterrupted
#     run on the same rank count (1 and 2 ranks): the last particle snapshot and every row of
#     coupling.csv; the output files hold each snapshot once;
#  2. the same checkpoint restarted on another rank count (2 -> 1) agrees in its first step to
#     the pressure solver's tolerance (its iterates depend on the partition);
#  3. SIGTERM (a lone process) or SIGUSR1 (through mpirun) during the flow stage leaves a fresh
#     checkpoint and a clean exit (status 4, stopped before time.end), and the restart finishes
#     the run; in the settling stage too, whose restart after a kill ends bitwise the run never
#     killed;
#  4. SIGKILL while checkpointing every step (tried until it lands inside a checkpoint write,
#     4 times at most): the restart starts from the last complete checkpoint and finishes;
#  5. --from another run's settled bed: bitwise that run with the same case, the same t = 0 bed
#     with another inflow.
# Usage: restart_test.sh TUBEBED SOURCE_DIR WORK_DIR PYTHON
set -euo pipefail
tubebed=$1 source=$2 work=$3 python=$4
case_file=$source/tests/cases/restart-small.yaml
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
run() { local ranks=$1; shift; mpirun -n "$ranks" "$tubebed" run "$case_file" "$@"; }

compare() { # compare.py DIR_A DIR_B MODE
  "$python" - "$@" <<'PY'
import sys, h5py, numpy as np
a, b, mode = sys.argv[1:4]
def snapshots(path):
    with h5py.File(path, "r") as f:
        steps = sorted(k for k in f if k.startswith("step_"))
        g = f[steps[-1]]
        order = np.argsort(g["id"][()])
        return steps, g["position"][()][order], g["velocity"][()][order]
sa, pa, va = snapshots(f"{a}/particles.h5")
sb, pb, vb = snapshots(f"{b}/particles.h5")
ok = sa == sb
print(f"snapshots {len(sa)} and {len(sb)}, same steps: {ok}")
ca = np.genfromtxt(f"{a}/coupling.csv", delimiter=",", names=True)
cb = np.genfromtxt(f"{b}/coupling.csv", delimiter=",", names=True)
if mode == "bitwise":
    same = np.array_equal(pa, pb) and np.array_equal(va, vb)
    rows = open(f"{a}/coupling.csv").read() == open(f"{b}/coupling.csv").read()
    print(f"last snapshot bitwise equal: {same}; coupling.csv identical: {rows}")
    ok = ok and same and rows
else:  # first step after the restart, to the pressure tolerance
    k = int(mode)
    dp = abs(ca["inlet_pressure"][k] / cb["inlet_pressure"][k] - 1)
    dv = abs(ca["mean_vz"][k] - cb["mean_vz"][k])
    print(f"first step after the restart: inlet p_rgh {dp:.2e} (relative), mean v_z {dv:.2e} m/s")
    ok = ok and dp < 1e-5 and dv < 1e-8
sys.exit(0 if ok else 1)
PY
}

# 1. bitwise restart on 1 and 2 ranks
for ranks in 1 2; do
  run "$ranks" -o "$work/full-$ranks" >"$work/full-$ranks.out" 2>&1 || fail "full run on $ranks ranks"
  cp -r "$work/full-$ranks" "$work/restart-$ranks"
  run "$ranks" --restart "$work/restart-$ranks" >"$work/restart-$ranks.out" 2>&1 ||
    fail "restart on $ranks ranks"
  grep -q "restart from" "$work/restart-$ranks/log.txt" || fail "no restart in the log ($ranks ranks)"
  compare "$work/full-$ranks" "$work/restart-$ranks" bitwise || fail "restart on $ranks ranks differs"
done

# 1b. the same on 2 ranks with the DEM on slabs of its own (parallel.dem_partition: particles):
#     the particles go there and back every fluid step, and a restart must find them in the order
#     the run had
run 2 -o "$work/full-2p" --set parallel.dem_partition=particles >"$work/full-2p.out" 2>&1 ||
  fail "full run on 2 ranks, DEM on its own slabs"
grep -q "slabs of their own" "$work/full-2p/log.txt" || fail "no DEM slabs in the log"
# Its contact networks come from the DEM's slabs (kept across the way back): every contact once,
# between beads that overlap in the snapshot, with a force.
"$python" - "$work/full-2p/particles.h5" <<'PY' || fail "contact network with the DEM's slabs"
import sys, h5py, numpy as np
ok = True
with h5py.File(sys.argv[1], "r") as f:
    steps = [k for k in sorted(f) if k.startswith("step_") and "contacts" in f[k]]
    for k in steps:
        g = f[k]
        c = g["contacts"][()]
        order = np.argsort(g["id"][()])
        ids, x, r = g["id"][()][order], g["position"][()][order], g["radius"][()][order]
        pairs = c[(c["id_a"] >= 0) & (c["id_b"] >= 0)]
        a, b = np.searchsorted(ids, pairs["id_a"]), np.searchsorted(ids, pairs["id_b"])
        gap = np.linalg.norm(x[a] - x[b], axis=1) - r[a] - r[b]
        once = len({tuple(sorted(p)) for p in zip(c["id_a"], c["id_b"])}) == len(c)
        good = len(pairs) >= 20 and once and bool(np.all(gap < 0)) and bool(np.all(c["force"] > 0))
        print(f"{k}: {len(c)} contacts ({len(pairs)} between beads), each once and overlapping: {good}")
        ok = ok and good
sys.exit(0 if ok and steps else 1)
PY
cp -r "$work/full-2p" "$work/restart-2p"
run 2 --restart "$work/restart-2p" --set parallel.dem_partition=particles \
  >"$work/restart-2p.out" 2>&1 ||
  fail "restart on 2 ranks, DEM on its own slabs"
grep -q "slabs of their own" "$work/restart-2p.out" || fail "no DEM slabs in the restart"
compare "$work/full-2p" "$work/restart-2p" bitwise || fail "restart with the DEM's slabs differs"

# 2. a 2-rank checkpoint continued on 1 rank (row 101 of coupling.csv: step 101)
cp -r "$work/full-2" "$work/other-count"
run 1 --restart "$work/other-count" >"$work/other-count.out" 2>&1 || fail "restart 2 -> 1 ranks"
compare "$work/full-2" "$work/other-count" 100 || fail "restart 2 -> 1 ranks: first step differs"

# 3. SIGTERM to a lone process, and SIGUSR1 to mpirun (which forwards SIGUSR1 to the ranks;
#    on SIGTERM it kills them itself), in the flow stage
stop_test() { # stop_test NAME SIGNAL COMMAND...
  local name=$1 signal=$2 status=0 pid
  shift 2
  "$@" -o "$work/$name" --set time.end=5 >"$work/$name.out" 2>&1 &
  pid=$!
  for _ in $(seq 1 600); do
    grep -q "^[0-9]" "$work/$name/monitor.csv" 2>/dev/null && break
    sleep 0.1
  done
  kill "-$signal" "$pid"
  wait "$pid" || status=$?
  [[ $status -eq 4 ]] || fail "$signal: exit status $status (4 expected: stopped on request)"
  grep -q "stopped at t = " "$work/$name/log.txt" || fail "$signal: no clean stop in the log"
  [[ -f "$work/$name/checkpoint.h5" ]] || fail "$signal: no checkpoint"
  run 2 --restart "$work/$name" --set time.end=0.4 >"$work/$name-restart.out" 2>&1 ||
    fail "$signal: the restart failed"
  grep -q "100.0 %" "$work/$name-restart.out" || fail "$signal: the restart did not finish"
}
stop_test term TERM "$tubebed" run "$case_file"
stop_test usr1 USR1 mpirun -n 2 "$tubebed" run "$case_file"

# 3b. SIGUSR1 in the settling stage (a bed that never comes to rest): a clean stop with status 4
#     after a checkpoint of the stage; the restart settles on from it (settling.csv continues,
#     each time once, in order) and then runs the flow stage, with its t = 0 snapshot.
"$tubebed" run "$case_file" -o "$work/settling-stop" --set time.settle=5 \
  --set time.rest_velocity=1.0e-9 >"$work/settling-stop.out" 2>&1 &
pid=$!
# Two rows at least: the stop then comes after the first, which the check below needs.
for _ in $(seq 1 600); do
  [[ $(grep -c "^[0-9]" "$work/settling-stop/settling.csv" 2>/dev/null) -ge 2 ]] && break
  sleep 0.1
done
status=0
kill -USR1 "$pid"
wait "$pid" || status=$?
[[ $status -eq 4 ]] || fail "USR1 in the settling stage: exit status $status (4 expected)"
grep -q "of the settling stage on request" "$work/settling-stop/log.txt" ||
  fail "USR1 in the settling stage: no clean stop in the log"
[[ -f "$work/settling-stop/checkpoint.h5" ]] || fail "USR1 in the settling stage: no checkpoint"
stopped_at=$(tail -n 1 "$work/settling-stop/settling.csv" | cut -d, -f1)
run 1 --restart "$work/settling-stop" --set time.settle=0.3 --set time.rest_velocity=1.0e-9 \
  --set time.end=0.02 >"$work/settling-restart.out" 2>&1 || fail "settling restart failed"
grep -q "settling stage continued at t = " "$work/settling-stop/log.txt" ||
  fail "settling restart: the stage did not continue"
grep -q "100.0 %" "$work/settling-restart.out" || fail "settling restart: the flow did not finish"
"$python" - "$work/settling-stop" "$stopped_at" <<'PY' || fail "settling restart: files"
import sys, h5py, numpy as np
run, stopped_at = sys.argv[1], float(sys.argv[2])
t = np.genfromtxt(f"{run}/settling.csv", delimiter=",", names=True)["time"]
with h5py.File(f"{run}/particles.h5", "r") as f:
    first = min(f[k].attrs["time"] for k in f if k.startswith("step_"))
# One row per monitor interval (0.005 s), none twice, none missing across the restart.
even = bool(np.allclose(np.diff(t), 0.005, rtol=0, atol=1e-9))
ok = even and t[0] < stopped_at < t[-1] and abs(t[-1] - 0.3) < 1e-9
print(f"settling.csv: {t.size} rows from {t[0]} to {t[-1]} s, stopped at {stopped_at} s, "
      f"evenly spaced: {even}; first snapshot at t = {first}")
sys.exit(0 if ok and first == 0.0 else 1)
PY
# 3c. Killed in the settling stage after its first checkpoint (output.checkpoint_interval): the
#     restart settles on from that checkpoint and ends bitwise the uninterrupted run, which wrote
#     the same checkpoints (each rebuilds the pair lists and the pressure solver as a restart
#     does): settling rows (bar the clocks), last snapshot, coupling.csv.
settle_args=(--set time.settle=0.3 --set time.rest_velocity=1.0e-9 --set time.end=0.02)
run 1 -o "$work/settling-whole" "${settle_args[@]}" >"$work/settling-whole.out" 2>&1 ||
  fail "settling: the uninterrupted run failed"
"$tubebed" run "$case_file" -o "$work/settling-killed" "${settle_args[@]}" >"$work/settling-killed.out" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  grep -q "checkpoint at t = .* of the settling stage" "$work/settling-killed/log.txt" 2>/dev/null && break
  sleep 0.1
done
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
grep -q "settling stage: at rest\|flow stage" "$work/settling-killed/log.txt" &&
  fail "settling kill: the run left the settling stage before the kill"
run 1 --restart "$work/settling-killed" "${settle_args[@]}" >"$work/settling-killed-restart.out" 2>&1 ||
  fail "settling kill: the restart failed"
compare "$work/settling-whole" "$work/settling-killed" bitwise || fail "settling kill: the restart differs"
"$python" - "$work/settling-whole" "$work/settling-killed" <<'PY' || fail "settling kill: settling.csv differs"
import sys, numpy as np
a, b = (np.genfromtxt(f"{d}/settling.csv", delimiter=",", names=True) for d in sys.argv[1:3])
physical = [n for n in a.dtype.names if n not in ("wall_time", "cpu_time")]
same = a.shape == b.shape and all(np.array_equal(a[n], b[n]) for n in physical)
print(f"settling.csv: {a.size} and {b.size} rows, {', '.join(physical)} bitwise equal: {same}")
sys.exit(0 if same else 1)
PY

# 4. SIGKILL while checkpointing every step: up to 4 tries to land inside a write (a .tmp
#    left behind); either way the restart must work.
for attempt in 1 2 3 4; do
  rm -rf "$work/kill"
  # The process itself, not mpirun: SIGKILL to mpirun would leave its rank running.
  "$tubebed" run "$case_file" -o "$work/kill" --set output.checkpoint_interval=5.0e-4 \
    --set time.end=5 >"$work/kill.out" 2>&1 &
  pid=$!
  for _ in $(seq 1 600); do
    [[ -f "$work/kill/checkpoint.h5" ]] && break
    sleep 0.1
  done
  sleep "0.$((RANDOM % 10))"
  kill -KILL "$pid" || true
  wait "$pid" 2>/dev/null || true
  if [[ -f "$work/kill/checkpoint.h5.tmp" ]]; then
    echo "try $attempt: killed inside a checkpoint write (a .tmp was left)"
    break
  fi
  echo "try $attempt: killed between checkpoint writes"
done
# What a kill inside a write leaves, for certain: a torn checkpoint.h5.tmp (the write goes there
# and is renamed only when complete), next to the previous checkpoint.
[[ -f "$work/kill/checkpoint.h5.tmp" ]] || head -c 3000 "$work/kill/checkpoint.h5" >"$work/kill/checkpoint.h5.tmp"
run 1 --restart "$work/kill" --set time.end=0.6 --set output.checkpoint_interval=0.05 \
  >"$work/kill-restart.out" 2>&1 || fail "SIGKILL: the restart failed"
grep -q "restart from" "$work/kill/log.txt" || fail "SIGKILL: no restart in the log"

# 5. --from: the flow stage started from another run's settled bed (settled.h5). With the same
#    case it is bitwise the run itself; with another inflow its t = 0 snapshot is the same bed.
[[ -f "$work/full-1/settled.h5" ]] || fail "--from: the settling stage wrote no settled.h5"
run 1 -o "$work/from-same" --from "$work/full-1" >"$work/from-same.out" 2>&1 || fail "--from (same case)"
grep -q "settling stage" "$work/from-same/log.txt" && fail "--from: the run settled again"
cmp -s "$work/full-1/coupling.csv" "$work/from-same/coupling.csv" ||
  fail "--from with the same case: coupling.csv differs from the run it started from"
run 2 -o "$work/from-other" --from "$work/full-1" --set fluid.inlet_velocity=0.137 \
  >"$work/from-other.out" 2>&1 || fail "--from (another inflow, 2 ranks)"
"$python" - "$work/full-1" "$work/from-other" <<'PY' || fail "--from: the t = 0 bed differs"
import sys, h5py, numpy as np
def first(path):
    with h5py.File(f"{path}/particles.h5", "r") as f:
        g = f["step_00000000"]
        order = np.argsort(g["id"][()])
        return g["position"][()][order]
same = np.array_equal(first(sys.argv[1]), first(sys.argv[2]))
print(f"--from: t = 0 bed bitwise equal to the settled bed: {same}")
sys.exit(0 if same else 1)
PY

echo "restart tests: $failures failure(s)"
exit $((failures > 0))
