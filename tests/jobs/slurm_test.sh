#!/usr/bin/env bash
# A real Slurm run of the sweep tools: Debian's slurm-wlm and munge configured as a one-node
# cluster in a scratch folder (munged, slurmctld and slurmd on this host, on ports of their own),
# then jobs/sweep.py --slurm submits a job array of two tiny DEM-only cases
# (tests/cases/pour-small.yaml, two insertion seeds) through jobs/slurm/run-case.sbatch, and
# the test checks that both tasks finished (DONE, a particle file each) and that Slurm saw them
# end. Usage: slurm_test.sh TUBEBED_BIN WORK_DIR PYTHON
# Exit status 77 (ctest: skipped) where no cluster can be started: the daemons are not installed,
# or they do not come up (a container without the rights they need); the message says which.
set -euo pipefail
tubebed=$1 work=$2 python=$3
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

skip() {
  echo "SKIP: $*"
  exit 77
}
fail() {
  echo "FAIL: $*"
  for log in "$work"/*.log; do
    [[ -f "$log" ]] && { echo "---- $log"; tail -20 "$log"; }
  done
  exit 1
}

for daemon in munged slurmctld slurmd sbatch squeue sinfo; do
  command -v "$daemon" >/dev/null 2>&1 || skip "$daemon is not installed (apt-get install slurm-wlm munge)"
done
[[ $(id -u) -eq 0 ]] || skip "slurmd must run as root to start jobs"

rm -rf "$work"
mkdir -p "$work/state" "$work/spool" "$work/munge"
chmod 700 "$work/munge"
host=$(hostname -s)

cleanup() {
  for pid_file in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    if [[ -f "$pid_file" ]]; then
      kill "$(cat "$pid_file")" 2>/dev/null || true
    fi
  done
}
trap cleanup EXIT

# munge: a fresh key and a socket in the scratch folder (no system service touched).
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munged.log" \
  --seed-file="$work/munge/seed" || skip "munged did not start (see $work/munged.log)"

# Ports away from a site's own Slurm (6817/6818).
cat >"$work/slurm.conf" <<EOF
ClusterName=tubebedtest
SlurmctldHost=$host
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SwitchType=switch/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF" || skip "slurmctld did not start (see $work/slurmctld.log)"
slurmd -f "$SLURM_CONF" || skip "slurmd did not start (see $work/slurmd.log)"

# Up when the node answers as idle (a minute at most).
for _ in $(seq 60); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  [[ "$state" == idle* ]] && break
  sleep 1
done
[[ "$state" == idle* ]] || skip "the one-node cluster did not come up (node state '$state')"
echo "slurm: one-node cluster up on $host"

# The sweep: two points, one task each, submitted as one array.
printf 'dem.insertion_seed: [1, 2]\n' >"$work/grid.yaml"
TUBEBED_BIN=$tubebed "$python" "$root/jobs/sweep.py" "$root/tests/cases/pour-small.yaml" \
  "$work/grid.yaml" "$work/sweep" --slurm -n 1 --sbatch-args=--time=00:10:00 \
  >"$work/submit.txt" 2>&1 || fail "sweep --slurm failed: $(cat "$work/submit.txt")"
job=$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' "$work/submit.txt")
[[ -n "$job" ]] || fail "no job id in: $(cat "$work/submit.txt")"
echo "slurm: array job $job submitted"

# Both tasks finish within five minutes (each is a few seconds of DEM).
for _ in $(seq 300); do
  [[ -z "$(squeue -h -j "$job" 2>/dev/null)" ]] && break
  sleep 1
done
if [[ -n "$(squeue -h -j "$job" 2>/dev/null)" ]]; then
  fail "array job $job still queued or running after 5 minutes"
fi
echo "slurm: array job $job left the queue"

points=0
for folder in "$work"/sweep/*/; do
  [[ -f "$folder/case.yaml" ]] || continue
  points=$((points + 1))
  [[ -f "$folder/DONE" ]] || fail "$folder has no DONE (task output: $(cat "$work"/sweep/slurm-*.out 2>/dev/null | tail -20))"
  [[ -s "$folder/particles.h5" ]] || fail "$folder has no particles.h5"
done
[[ $points -eq 2 ]] || fail "expected 2 sweep points, found $points"
echo "slurm: both points of the array finished (DONE and particles.h5 in each)"
