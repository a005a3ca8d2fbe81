#!/usr/bin/env bash
# Coupled speed benchmark: the paper's case II at Ū = 0.137 m/s with its settings
# (cases/paper/II-0.137.yaml: tube-32k, Δt_f = 5e-4 s, the DEM step the time-step check
# allows, 150 + 250 beads) for a fixed stretch of simulated time on 1 and 2 ranks: wall time
# per simulated second and the split between DEM, void fraction, fluid, forces and output from
# the run's timers (rank 0), ending with one line per rank count
#   case II: S wall seconds per simulated second (N ranks)
# The stretch starts at the insertion (no settling stage), so the beads are falling in still
# water plus the inflow: the contact count is lower than in the settled bed.
# Environment: BUILD_DIR (default build), SIM_TIME (simulated seconds, default 0.05), JOBS,
# CASE (default cases/paper/II-0.137.yaml), EXTRA (more --set options, e.g. for softened E).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh
build=${BUILD_DIR:-build}
sim_time=${SIM_TIME:-0.05}
case_file=${CASE:-cases/paper/II-0.137.yaml}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "${JOBS:-2}" --target tubebed >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== tubebed coupled benchmark, $(date -u '+%Y-%m-%d %H:%M UTC'), $(getconf _NPROCESSORS_ONLN) cores =="
echo "case $case_file, $sim_time s of flow; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A per_second
for ranks in 1 2; do
    echo
    echo "== $ranks rank(s) =="
    # shellcheck disable=SC2086
    mpiexec -n "$ranks" "$root/$build/bin/tubebed" run "$case_file" -o "$work/run-$ranks" \
        --set time.settle=0 --set "time.end=$sim_time" --set output.particles_interval=0.01 \
        --set output.fields_interval=0.1 ${EXTRA:-} >"$work/out-$ranks.txt" 2>&1
    sed -n '/^timers/,$p' "$work/out-$ranks.txt"
    wall=$(sed -n 's/^wall time \([0-9.]*\) s$/\1/p' "$work/out-$ranks.txt")
    per_second[$ranks]=$(awk -v w="$wall" -v t="$sim_time" 'BEGIN { printf "%.0f", w / t }')
done
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
for ranks in 1 2; do
    echo "case II: ${per_second[$ranks]} wall seconds per simulated second ($ranks ranks)"
done
