#!/usr/bin/env bash
# The full stability map (tests/stability/STABILITY.md): every point of every series, one
# single-rank run at a time (about 5 minutes on one core), then its map and table
# (python3 -m postproc stability). An interrupted map resumes where it stopped.
# Usage: jobs/stability.sh [OUT_DIR] [stability.py run options, e.g. --series dem_step]
#        (default OUT_DIR runs/stability of the repository; the binary: TUBEBED_BIN, else build/bin/tubebed)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,6p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 2
fi
out=${1:-$root/runs/stability}
shift || true
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh
python=$(tubebed_python)
status=0
"$python" tests/stability/stability.py run "$out" --subset full \
  --tubebed "${TUBEBED_BIN:-$root/build/bin/tubebed}" "$@" || status=$?
"$python" -m postproc stability "$out"
exit "$status"
