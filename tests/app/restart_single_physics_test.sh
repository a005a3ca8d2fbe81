#!/usr/bin/env bash
# Checkpoint and restart of the runs with one half of the physics: a DEM-only pour
# (tests/cases/pour-small.yaml) and a fluid-only flow (the demo tube without its particles).
#  1. restarted from its halfway checkpoint on 2 ranks, each ends bitwise the uninterrupted
#     run: the DEM's last particle snapshot with its contact network (each contact once, between
#     beads that overlap) and monitor.csv (bar the clocks), the fluid's last
#     fields and coupling.csv; the files hold each snapshot once;
#  2. SIGUSR1 through mpirun (DEM-only) and SIGTERM to a lone process (fluid-only) stop with
#     status 4 after a checkpoint, and the restart (on 1 rank) finishes the run with its monitor
#     rows evenly spaced across the stop;
#  3. a checkpoint restarted by a case of another kind of run is refused, naming both kinds,
#     before the run folder is touched;
#  4. a restart refused by a later check (the DEM step) leaves case.yaml and the data as they were;
#  5. a fresh run over an earlier one removes the earlier checkpoint.
# Usage: restart_single_physics_test.sh TUBEBED SOURCE_DIR WORK_DIR PYTHON
set -euo pipefail
tubebed=$1 source=$2 work=$3 python=$4
dem_case=$source/tests/cases/pour-small.yaml
fluid_case=$source/tests/cases/restart-small.yaml
fluid_only=(--set physics.particles=false)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

compare() { # compare KIND DIR_A DIR_B: the last snapshot and the monitor rows, bitwise
  "$python" - "$@" <<'PY'
import sys, h5py, numpy as np
kind, a, b = sys.argv[1:4]
def last(path, names):  # the snapshot names, their times, and the last one's columns by id
    with h5py.File(path, "r") as f:
        steps = sorted(k for k in f if k.startswith("step_"))
        times = [float(f[k].attrs["time"]) for k in steps]
        g = f[steps[-1]]
        order = np.argsort(g["id"][()]) if "id" in g else slice(None)
        return (steps, times), [g[n][()][order] for n in names]
def contacts(path):  # the last snapshot's contact list, sorted by its pair of ids
    with h5py.File(path, "r") as f:
        c = f[sorted(k for k in f if k.startswith("step_"))[-1]]["contacts"][()]
        return c[np.lexsort((c["id_b"], c["id_a"]))]
if kind == "dem":
    h5, names, rows, clocks = "particles.h5", ["position", "velocity"], "monitor.csv", True
else:
    h5, names, rows, clocks = "fields.h5", ["U", "p"], "coupling.csv", False
sa, va = last(f"{a}/{h5}", names)
sb, vb = last(f"{b}/{h5}", names)
same_steps = sa == sb and len(set(sb[1])) == len(sb[1])  # no snapshot time twice
same = all(np.array_equal(x, y) for x, y in zip(va, vb))
if kind == "dem":  # the contact network, each contact once, between beads that overlap
    ca, cb = contacts(f"{a}/{h5}"), contacts(f"{b}/{h5}")
    ids, pa, ra = last(f"{a}/{h5}", ["id", "position", "radius"])[1]  # rows in id order
    pairs = ca[(ca["id_a"] >= 0) & (ca["id_b"] >= 0)]
    gap = (np.linalg.norm(pa[np.searchsorted(ids, pairs["id_a"])] -
                          pa[np.searchsorted(ids, pairs["id_b"])], axis=1) -
           ra[np.searchsorted(ids, pairs["id_a"])] - ra[np.searchsorted(ids, pairs["id_b"])])
    with_contacts = [[k for k in h5py.File(f"{d}/{h5}", "r") if "contacts" in h5py.File(
        f"{d}/{h5}", "r")[k]] for d in (a, b)]
    print(f"snapshots with a contact network: {with_contacts[0]} and {with_contacts[1]}")
    keys = {tuple(sorted(k)) for k in zip(ca["id_a"], ca["id_b"])}
    network = (np.array_equal(ca, cb) and len(with_contacts[0]) == 3
               and with_contacts[0] == with_contacts[1] and len(pairs) >= 20 and len(keys) == len(ca)
               and bool(np.all(gap < 0)) and bool(np.all(ca["force"] > 0)))
    print(f"contacts: {len(ca)} ({len(pairs)} between beads), each once, overlapping, "
          f"equal after the restart: {network}")
    same = same and network
ra, rb = (np.genfromtxt(f"{d}/{rows}", delimiter=",", names=True) for d in (a, b))
physical = [n for n in ra.dtype.names if n not in ("wall_time", "cpu_time")]
same_rows = ra.shape == rb.shape and all(np.array_equal(ra[n], rb[n], equal_nan=True)
                                         for n in physical)
print(f"{kind}: {len(sa[0])} and {len(sb[0])} snapshots (same steps: {same_steps}), last bitwise "
      f"equal: {same}; {rows}: {ra.size} and {rb.size} rows, equal: {same_rows}")
sys.exit(0 if same_steps and same and same_rows else 1)
PY
}

# 1. restart from the halfway checkpoint, 2 ranks
# Contacts every 0.075 s go with the snapshots at 0.08 and 0.15: the one at 0.08 falls due at the
# checkpoint (0.075) but is written after it.
dem_args=(--set time.end=0.15 --set output.checkpoint_interval=0.075 --set output.particles_interval=0.02
  --set output.contacts_interval=0.075)
mpirun -n 2 "$tubebed" run "$dem_case" -o "$work/dem-full" "${dem_args[@]}" >"$work/dem-full.out" 2>&1 ||
  fail "DEM: the uninterrupted run failed"
[[ -f "$work/dem-full/checkpoint.h5" ]] || fail "DEM: no checkpoint at output.checkpoint_interval"
cp -r "$work/dem-full" "$work/dem-restart"
mpirun -n 2 "$tubebed" run "$dem_case" --restart "$work/dem-restart" "${dem_args[@]}" \
  >"$work/dem-restart.out" 2>&1 || fail "DEM: the restart failed"
grep -q "restart from .* at t = 0.075 s" "$work/dem-restart/log.txt" || fail "DEM: no restart in the log"
compare dem "$work/dem-full" "$work/dem-restart" || fail "DEM: the restart differs"

mpirun -n 2 "$tubebed" run "$fluid_case" -o "$work/fluid-full" "${fluid_only[@]}" >"$work/fluid-full.out" 2>&1 ||
  fail "fluid: the uninterrupted run failed"
cp -r "$work/fluid-full" "$work/fluid-restart"
mpirun -n 2 "$tubebed" run "$fluid_case" --restart "$work/fluid-restart" "${fluid_only[@]}" \
  >"$work/fluid-restart.out" 2>&1 || fail "fluid: the restart failed"
grep -q "restart from .* at t = 0.05 s" "$work/fluid-restart/log.txt" || fail "fluid: no restart in the log"
compare fluid "$work/fluid-full" "$work/fluid-restart" || fail "fluid: the restart differs"

# 2. a clean stop on a signal, then the restart on 1 rank
# stop_test NAME SIGNAL ROWS_FILE END CASE [LAUNCHER...]: the run of CASE (with the options in
# `extra`), under LAUNCHER (e.g. mpirun -n 2) or alone, signalled after its third row.
stop_test() {
  local name=$1 signal=$2 rows=$3 end=$4 case_file=$5 status=0 pid
  shift 5
  "$@" "$tubebed" run "$case_file" "${extra[@]}" -o "$work/$name" --set time.end=5 \
    >"$work/$name.out" 2>&1 &
  pid=$!
  for _ in $(seq 1 600); do
    [[ $(grep -c "^[0-9]" "$work/$name/$rows" 2>/dev/null) -ge 3 ]] && break
    sleep 0.1
  done
  kill "-$signal" "$pid"
  wait "$pid" || status=$?
  [[ $status -eq 4 ]] || fail "$name: exit status $status (4 expected: stopped on request)"
  grep -q "stopped at t = " "$work/$name/log.txt" || fail "$name: no clean stop in the log"
  [[ -f "$work/$name/checkpoint.h5" ]] || fail "$name: no checkpoint"
  local stopped_at
  stopped_at=$(grep -o "stopped at t = [0-9.e+-]*" "$work/$name/log.txt" | tail -n 1 | cut -d' ' -f5)
  mpirun -n 1 "$tubebed" run "$case_file" --restart "$work/$name" --set time.end="$end" \
    "${extra[@]}" >"$work/$name-restart.out" 2>&1 || fail "$name: the restart failed"
  grep -q "100.0 %" "$work/$name-restart.out" || fail "$name: the restart did not finish"
  "$python" - "$work/$name/$rows" "$stopped_at" "$end" <<'PY' || fail "$name: $rows across the stop"
import sys, numpy as np
path, stopped_at, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
t = np.genfromtxt(path, delimiter=",", names=True)["time"]
step = np.diff(t)
even = bool(np.allclose(step, step[0], rtol=1e-6, atol=1e-12))
ok = even and t[0] < stopped_at < t[-1] and abs(t[-1] - end) < 1e-9
print(f"{path}: {t.size} rows from {t[0]} to {t[-1]} s, stopped at {stopped_at} s, "
      f"evenly spaced: {even}")
sys.exit(0 if ok else 1)
PY
}
extra=()
stop_test dem-usr1 USR1 monitor.csv 0.5 "$dem_case" mpirun -n 2
extra=("${fluid_only[@]}")
stop_test fluid-term TERM coupling.csv 0.2 "$fluid_case"

# 3. the kinds of run do not mix
#    The refusal comes before the run folder is touched: its case.yaml and log.txt stay as they were.
status=0
cp "$work/dem-full/case.yaml" "$work/dem-full/log.txt" "$work/"
"$tubebed" run "$fluid_case" --restart "$work/dem-full" >"$work/mixed.out" 2>&1 || status=$?
[[ $status -eq 2 ]] || fail "mixed kinds: exit status $status (2 expected: an input error)"
grep -q "a checkpoint of a DEM-only run; this case is a coupled run" "$work/mixed.out" ||
  fail "mixed kinds: the error does not name both kinds"
{ cmp -s "$work/case.yaml" "$work/dem-full/case.yaml" && cmp -s "$work/log.txt" "$work/dem-full/log.txt"; } ||
  fail "mixed kinds: the refused restart changed the run folder"

# 4. a restart refused by a check that needs the domain built (the DEM step against the Hertz
#    contact time) leaves the run's files as they were; only its log tells of the attempt.
status=0
files=(case.yaml particles.h5 monitor.csv checkpoint.h5)
before=$(cd "$work/dem-full" && sha256sum "${files[@]}")
"$tubebed" run "$dem_case" --restart "$work/dem-full" "${dem_args[@]}" --set time.dem_dt=4e-4 \
  >"$work/late.out" 2>&1 || status=$?
[[ $status -eq 2 ]] || fail "late refusal: exit status $status (2 expected: an input error)"
grep -q "largest allowed step" "$work/late.out" || fail "late refusal: no largest allowed step in the error"
[[ "$(cd "$work/dem-full" && sha256sum "${files[@]}")" == "$before" ]] ||
  fail "late refusal: the refused restart changed the run's files"

# 5. a fresh run in a folder of an earlier one takes away the earlier checkpoint, which a later
#    --restart would otherwise continue with this run's files
cp -r "$work/dem-full" "$work/dem-again"
"$tubebed" run "$dem_case" -o "$work/dem-again" --set time.end=0.01 \
  --set output.checkpoint_interval=0 >"$work/dem-again.out" 2>&1 || fail "fresh run over an earlier one failed"
[[ ! -e "$work/dem-again/checkpoint.h5" ]] || fail "fresh run: the earlier run's checkpoint.h5 is still there"
grep -q "removed .*checkpoint.h5 of an earlier run" "$work/dem-again/log.txt" ||
  fail "fresh run: the log does not say the earlier checkpoint was removed"

echo "single-physics restart tests: $failures failure(s)"
exit $((failures > 0))
