#!/usr/bin/env bash
# The first command of the README: installs what is missing, builds tubebed, meshes the
# paper's 32 000-cell tube and runs cases/demo.yaml on 2 ranks with both partitioners.
# The summary goes to runs/quickstart/summary.txt. Environment: BUILD_DIR, JOBS, RANKS.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

jobs/install-deps.sh
build=${BUILD_DIR:-build}
ranks=${RANKS:-2}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTUBEBED_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "${JOBS:-2}"

out=runs/quickstart
mkdir -p "$out"
summary=$out/summary.txt
{
  echo "== tubebed quick start, $(date -u '+%Y-%m-%d %H:%M UTC') =="
  echo
  echo "== mesh: mesh/tube-32k.yaml =="
  /usr/bin/time -f "tubebed-mesh wall time: %e s, peak memory %M kB" \
    "$build/bin/tubebed-mesh" mesh/tube-32k.yaml -o "$out/tube-32k.h5" 2>&1
  for partitioner in slab metis; do
    echo
    echo "== run: cases/demo.yaml on $ranks ranks, partitioner $partitioner =="
    mpiexec -n "$ranks" "$build/bin/tubebed" run cases/demo.yaml -o "$out/demo-$partitioner" \
      --set "parallel.partitioner=$partitioner" 2>&1
  done
} | tee "$summary"
echo
echo "quick start done: $summary"
