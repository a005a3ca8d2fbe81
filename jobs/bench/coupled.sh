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
# CASE (default cases/paper/II-0.137.yaml), EXTRA (more --set options, e.g. for softened E),
# FROM (a run folder with settled.h5: start from that settled bed).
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
# Each configuration: "ranks balance". The 2-rank runs compare equal-cell slabs with the
# measured load balance (parallel.balance: measured).
configs=("1 cells" "2 cells" "2 measured")
declare -A per_second
from_args=()
if [[ -n "${FROM:-}" ]]; then
    # The flow stage from a settled bed (a run folder holding settled.h5): the bed's contacts
    # as in the paper runs, instead of beads falling from their insertion.
    from_args=(--from "$FROM")
    echo "starting from the settled bed of $FROM"
fi
for config in "${configs[@]}"; do
    read -r ranks balance <<<"$config"
    tag="$ranks-$balance"
    # The measured balance times the DEM on the fluid's slabs (cases/paper/base.yaml runs it on
    # slabs of its own, parallel.dem_partition: particles).
    dem_args=()
    [[ "$balance" == measured ]] && dem_args=(--set parallel.dem_partition=fluid)
    echo
    echo "== $ranks rank(s), balance $balance =="
    # shellcheck disable=SC2086
    mpiexec -n "$ranks" "$root/$build/bin/tubebed" run "$case_file" -o "$work/run-$tag" \
        "${from_args[@]}" --set time.settle=0 --set "time.end=$sim_time" \
        --set 'species[1].release_time=0' \
        --set output.particles_interval=0.01 --set output.fields_interval=0.1 \
        --set "parallel.balance=$balance" "${dem_args[@]}" ${EXTRA:-} >"$work/out-$tag.txt" 2>&1
    sed -n '/^timers/,$p' "$work/out-$tag.txt"
    grep -E '^balance at' "$work/out-$tag.txt" || true
    # Wall time of the stepping from monitor.csv (set-up excluded): last row against the first.
    per_second[$tag]=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; next }
        NR == 2 { t0 = $col["time"]; w0 = $col["wall_time"] }
        { t = $col["time"]; w = $col["wall_time"] }
        END { printf "%.0f", (w - w0) / (t - t0) }' "$work/run-$tag/monitor.csv")
done
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
for config in "${configs[@]}"; do
    read -r ranks balance <<<"$config"
    echo "case II: ${per_second[$ranks-$balance]} wall seconds per simulated second ($ranks ranks, balance $balance)"
done
awk -v one="${per_second[1-cells]}" -v cells="${per_second[2-cells]}" \
    -v measured="${per_second[2-measured]}" \
    'BEGIN { printf "2-rank speed-up: %.2fx (equal cells), %.2fx (measured balance)\n", one / cells, one / measured }'
