#!/usr/bin/env bash
# Fluid speed benchmark: the paper's single-phase setting on the 32 000-cell tube (Ū = 0.137
# m/s, water, laminar, Δt = 5e-4 s, 2 PISO correctors, pressure tolerance 1e-6 absolute with
# 0.01 relative on the first corrector and 0 on the final one, Gauss-linear convection as the
# peer case) for a fixed number of steps on 1 and 2 ranks, tubebed and OpenFOAM's pisoFoam in
# one go on the same mesh (exported from tubebed), then the ratio of the median wall times per
# step. Environment: BUILD_DIR (default build-bench; configured with the tests, where the
# driver lives), STEPS (timed steps, default 200), WARMUP (default 50), JOBS,
# TUBEBED_ARGS (extra driver or PETSc options), SKIP_PEER=1 (tubebed only).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh
build=${BUILD_DIR:-build-bench}
steps=${STEPS:-200}
warmup=${WARMUP:-50}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTUBEBED_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j "${JOBS:-2}" --target tubebed-bench-fluid >/dev/null
bench=$root/$build/bin/tubebed-bench-fluid
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== tubebed fluid benchmark, $(date -u '+%Y-%m-%d %H:%M UTC'), $(getconf _NPROCESSORS_ONLN) cores =="
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A ours peer
for ranks in 1 2; do
    echo
    echo "== tubebed, $ranks rank(s), $steps timed steps after $warmup =="
    # shellcheck disable=SC2086
    mpiexec -n "$ranks" "$bench" --steps "$steps" --warmup "$warmup" ${TUBEBED_ARGS:-} \
        | tee "$work/ours-$ranks.txt"
    ours[$ranks]=$(sed -n 's/^RESULT ms_per_step=//p' "$work/ours-$ranks.txt")
done
peer_available=1
if [ "${SKIP_PEER:-0}" != 1 ]; then
    for ranks in 1 2; do
        echo
        echo "== pisoFoam, $ranks rank(s), same mesh and settings, steps $((warmup + 1))-$((warmup + steps)) timed =="
        mkdir -p "$work/peer-$ranks"
        if BENCH_FLUID=$bench bash jobs/bench/peers/pisofoam_tube.sh "$work/peer-$ranks" "$ranks" \
            $((warmup + steps)) "$warmup" | tee "$work/peer-$ranks.txt"; then
            peer[$ranks]=$(sed -n 's/^PEER ms_per_step=\([0-9.]*\).*/\1/p' "$work/peer-$ranks.txt")
        else
            peer_available=0
        fi
    done
else
    peer_available=0
fi
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
if [ "$peer_available" = 1 ]; then
    ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", a / b }'; }
    echo "tubebed ms/step: ${ours[1]} (1 rank), ${ours[2]} (2 ranks); pisoFoam ms/step: ${peer[1]} (1 rank), ${peer[2]} (2 ranks)"
    echo "fluid speed-up vs pisoFoam: $(ratio "${peer[1]}" "${ours[1]}")× (1 rank), $(ratio "${peer[2]}" "${ours[2]}")× (2 ranks)"
else
    echo "tubebed ms/step: ${ours[1]} (1 rank), ${ours[2]} (2 ranks)"
    echo "fluid speed-up vs pisoFoam: not measured (pisoFoam unavailable or skipped; see above)"
fi
