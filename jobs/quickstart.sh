#!/usr/bin/env bash
# The first command of the README: installs what is missing, builds tubebed, meshes the
# paper's 32 000-cell tube, checks every communication path of cases/demo.yaml on 2 ranks with
# both partitioners, runs the demo (a short coupled layer inversion, about half a minute on 2
# cores) on 2 ranks and post-processes it into a report with plots. The summary goes to
# runs/quickstart/summary.txt. Environment: BUILD_DIR, JOBS, RANKS.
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
    echo "== self-test: cases/demo.yaml on $ranks ranks, partitioner $partitioner =="
    mpiexec -n "$ranks" "$build/bin/tubebed" selftest cases/demo.yaml \
      --set "parallel.partitioner=$partitioner" 2>&1
  done
  echo
  echo "== run: cases/demo.yaml on $ranks ranks (a short layer inversion: settling, then 6 s of flow) =="
  mpiexec -n "$ranks" "$build/bin/tubebed" run cases/demo.yaml -o "$out/demo" 2>&1
  echo
  echo "== post-processing: $out/demo =="
  # The figures are a by-product: a missing Python package must not hide the run's result.
  jobs/postproc.sh "$out/demo" report 2>&1 || echo "postproc report failed (exit $?)"
  echo "report: $out/demo/post/report.md"
} | tee "$summary"
echo
echo "quick start done: $summary"
echo "demo report: $out/demo/post/report.md"
