#!/usr/bin/env bash
# Builds tubebed with warnings as errors and runs the whole test suite (unit, 2-rank MPI,
# regression, post-processing) through ctest. Usage: tests/run.sh [extra ctest arguments]
# Environment: BUILD_DIR (default build), JOBS (default 2).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

jobs/install-deps.sh --test

build=${BUILD_DIR:-build}
jobs=${JOBS:-2}
PYTHON=$(tubebed_python)
export PYTHON
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTUBEBED_WERROR=ON -DTUBEBED_BUILD_TESTS=ON \
  -DTUBEBED_PYTHON="$PYTHON"
cmake --build "$build" -j "$jobs"
cd "$build"
ctest --output-on-failure --timeout 900 -j "$jobs" "$@"
