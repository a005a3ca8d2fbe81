#!/usr/bin/env bash
# The speed-against-accuracy study (issue 8): the points of jobs/speed-accuracy/grid.yaml
# around cases/paper/I-0.164.yaml, one setting changed at a time, run here two at a time on
# one rank each, then charted by `python3 -m postproc pareto` (pareto.png, pareto.md and
# pareto.csv in the output folder). README.md next to this file says what it runs.
#
# Usage: jobs/speed-accuracy/run.sh [--preview] [OUT_DIR]
#   default: the paper's settings (grid.yaml around cases/paper/I-0.164.yaml; days here) into
#            runs/speed-accuracy
#   --preview: the preview settings (preview-grid.yaml around preview-base.yaml, 15 s of flow;
#            about two hours here) into runs/speed-accuracy-preview
# Resumable: a point whose folder holds DONE is skipped, an interrupted one continues from
# its checkpoint; run the same command again. The chart is drawn from the points finished so
# far even when some failed (their status is listed).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

base=cases/paper/I-0.164.yaml grid=jobs/speed-accuracy/grid.yaml out=runs/speed-accuracy
if [[ ${1:-} == --preview ]]; then
  base=jobs/speed-accuracy/preview-base.yaml grid=jobs/speed-accuracy/preview-grid.yaml
  out=runs/speed-accuracy-preview
  shift
fi
out=${1:-$out}
python=$(tubebed_python)
status=0
"$python" jobs/sweep.py "$base" "$grid" "$out" \
  --one-at-a-time --local -j 2 -n 1 || status=$?
# Exit status 2: the grid or a case was refused, nothing ran; 1: some point failed or stopped.
[[ $status -eq 2 ]] && exit 2
"$python" -m postproc pareto "$out"
exit "$status"
