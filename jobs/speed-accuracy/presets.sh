#!/usr/bin/env bash
# The presets of cases/presets/ run on the study's base case beside the grid's points, so that
# `postproc pareto` charts them with the points and their cost and error are measured on the
# same case, machine and binary (jobs/speed-accuracy/run.sh calls this after the grid).
#
# Usage: jobs/speed-accuracy/presets.sh BASE_CASE OUT_DIR [PRESET...]
#   PRESET: a name in cases/presets/ (default: every preset there); each runs on one rank into
#   OUT_DIR/preset-NAME. Resumable as the grid: a folder holding DONE is skipped, an
#   interrupted run continues from its checkpoint. TUBEBED_BIN names the executable.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

[[ $# -ge 2 ]] || { echo "usage: presets.sh BASE_CASE OUT_DIR [PRESET...]" >&2; exit 2; }
base=$(realpath "$1") out=$2
shift 2
presets=("$@")
if [[ ${#presets[@]} -eq 0 ]]; then
  for file in cases/presets/*.yaml; do presets+=("$(basename "$file" .yaml)"); done
fi
bin=${TUBEBED_BIN:-$root/build/bin/tubebed}
# As jobs/sweep.py: no binding, so that runs side by side do not share one core.
export OMPI_MCA_hwloc_base_binding_policy=none
status=0
for preset in "${presets[@]}"; do
  file=$root/cases/presets/$preset.yaml
  [[ -f "$file" ]] || { echo "presets.sh: no preset $file" >&2; exit 2; }
  folder=$out/preset-$preset
  if [[ -f "$folder/DONE" ]]; then
    echo "presets: preset-$preset: skipped (DONE)"
    continue
  fi
  mkdir -p "$folder"
  # The base with the preset merged over it, resolved and validated as the grid's cases are.
  printf 'base: [%s, %s]\nname: preset-%s\n' "$base" "$file" "$preset" >"$folder/input.yaml"
  "$bin" check --no-cost "$folder/input.yaml" >"$folder/case.yaml"
  if [[ -f "$folder/checkpoint.h5" ]]; then where=(--restart "$folder"); else where=(-o "$folder"); fi
  start=$SECONDS
  code=0
  mpirun -n 1 "$bin" run "$folder/case.yaml" "${where[@]}" >>"$folder/stdout.txt" 2>&1 || code=$?
  if [[ $code -eq 0 ]]; then
    echo "$((SECONDS - start))" >"$folder/DONE"
    echo "presets: preset-$preset: finished in $((SECONDS - start)) s"
  else
    echo "presets: preset-$preset: FAILED (exit $code, $folder/stdout.txt)" >&2
    status=1
  fi
done
exit "$status"
