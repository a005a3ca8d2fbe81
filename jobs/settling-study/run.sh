#!/usr/bin/env bash
# The settling study: why the paper's beds stand higher at rest than the experiment's (see
# README.md next to this file). Settles each of the four beds (cases I-IV at 0.137 m/s with the
# faithful preset) in still water, with the alumina released with the aluminum or held until
# the aluminum has landed (the paper base), then varies the friction and the seed on case I; no
# flow stage. Runs two at a time on one rank each, about a minute apiece here, and
# tabulates the beds at rest (tabulate.py) into OUT_DIR/rest.md.
#
# Usage: jobs/settling-study/run.sh [OUT_DIR]     (default runs/settling-study)
# Resumable: run it again; finished points are skipped.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

out=${1:-runs/settling-study}
python=$(tubebed_python)
tubebed=${TUBEBED_BIN:-$root/build/bin/tubebed}
jobs=${JOBS:-2}
mkdir -p "$out/cases"

# Each point: "NAME|BED|--set options" (the options split on spaces; values hold none).
points=()
for bed in I II III IV; do
  points+=("$bed-together|$bed|species[1].release_time=0" "$bed-held|$bed|")
done
for mu in 0.3 0.2 0.1; do
  points+=("I-held-friction-$mu|I|species[1].friction=$mu species[2].friction=$mu")
done
# The tube wall alone smoother: an acrylic wall (E 3 GPa, ν 0.35) with friction 0.2.
points+=("I-held-wall-0.2|I|walls.tube.youngs_modulus=3.0e+9 walls.tube.poisson_ratio=0.35 walls.tube.restitution=0.5 walls.tube.friction=0.2")
for seed in 2 3; do
  points+=("I-held-seed-$seed|I|dem.insertion_seed=$seed")
done

settle_one() {
  local name=$1 bed=$2 options=$3
  local dir=$out/$name
  [[ -f "$dir/DONE" ]] && return 0
  local case_file=$out/cases/$name.yaml
  cat >"$case_file" <<CASE
# The settling study's point $name: case $bed's bed settled with the faithful preset.
base: [$root/cases/paper/$bed-0.137.yaml, $root/cases/presets/faithful.yaml]
name: settling-$name
time: {end: 0.002}
output: {fields_interval: 0.002, particles_interval: 0.002, checkpoint_interval: 0}
CASE
  local args=()
  for option in $options; do args+=(--set "$option"); done
  rm -rf "$dir"
  if mpirun -n 1 "$tubebed" run "$case_file" -o "$dir" "${args[@]}" >"$out/$name.txt" 2>&1; then
    touch "$dir/DONE"
    echo "settling-study: $name: $(grep -h 'settling stage: ' "$dir/log.txt" | tail -1)"
  else
    echo "settling-study: $name failed (see $out/$name.txt)" >&2
    return 1
  fi
}

status=0
running=0
for point in "${points[@]}"; do
  IFS='|' read -r name bed options <<<"$point"
  settle_one "$name" "$bed" "$options" &
  running=$((running + 1))
  if [[ $running -ge $jobs ]]; then
    wait -n || status=1
    running=$((running - 1))
  fi
done
while [[ $running -gt 0 ]]; do
  wait -n || status=1
  running=$((running - 1))
done
"$python" jobs/settling-study/tabulate.py "$out" >"$out/rest.md"
echo "settling-study: $out/rest.md"
exit "$status"
