#!/usr/bin/env bash
# The expansion study: why the simulated beds of the paper's scene rise as plugs (see
# README.md next to this file). Settles case I once (quick preview settings), then runs the
# points of grid.yaml from that bed, two at a time on one rank each, 8 s of flow apiece
# (about 5 minutes each here), and tabulates what carries each bed and its heights.
#
# Usage: jobs/expansion-study/run.sh [OUT_DIR]     (default runs/expansion-study)
# Resumable: run it again; finished points are skipped.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

out=${1:-runs/expansion-study}
python=$(tubebed_python)
tubebed=${TUBEBED_BIN:-$root/build/bin/tubebed}
base=jobs/expansion-study/I-0.137-preview.yaml
mkdir -p "$out"
if [[ ! -f "$out/settled/settled.h5" ]]; then
  echo "expansion-study: settling the bed"
  mpirun -n 1 "$tubebed" run "$base" -o "$out/settled" --set time.end=0.0005 \
    >"$out/settled.txt" 2>&1
fi
status=0
"$python" jobs/sweep.py "$base" jobs/expansion-study/grid.yaml "$out" --one-at-a-time \
  --from "$out/settled" --local -j "${JOBS:-2}" -n 1 || status=$?
[[ $status -eq 2 ]] && exit 2
points=()
for folder in "$out"/*/; do
  [[ -f "$folder/DONE" ]] && points+=("${folder%/}")
done
if [[ ${#points[@]} -gt 0 ]]; then
  "$python" -m postproc support "${points[@]}" --after 4 --out "$out/post"
  "$python" -m postproc compare "${points[@]}" --out "$out/post" >/dev/null
  echo "expansion-study: $out/post/support.md, $out/post/compare.md"
fi
exit "$status"
