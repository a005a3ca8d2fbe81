#!/usr/bin/env bash
# Not a test: kills io_crash_tool's writer at many moments and counts the runs whose files did
# not read back as required (docs/output.md, "written when").
# Usage: tests/unit/io/kill_scan.sh [TOOL] [FIRST_US] [STEP_US] [LAST_US]
#   (defaults build/bin/io_crash_tool 40000 100 100000: 601 kills over 60 ms, about 5 minutes)
set -uo pipefail
tool=${1:-build/bin/io_crash_tool}
first=${2:-40000} step=${3:-100} last=${4:-100000}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
folder=$(mktemp -d)
trap 'rm -rf "$folder"' EXIT
failed=0 total=0
for delay in $(seq "$first" "$step" "$last"); do
  rm -rf "$folder/run"
  total=$((total + 1))
  TUBEBED_CRASH_DELAY_US=$delay mpiexec -x TUBEBED_CRASH_DELAY_US -n 2 --oversubscribe \
    "$tool" write "$folder/run" during >/dev/null 2>&1
  if ! "$tool" check "$folder/run" during 2 >/dev/null 2>&1; then
    failed=$((failed + 1))
    echo "killed after $delay us: the files do not read back"
  fi
done
echo "kill_scan: $failed of $total kills left files that do not read back"
