#!/usr/bin/env bash
# The virtual mass study: does the virtual mass force change the inversion time of case I at
# 0.164 m/s by more than one run's own scatter? The paper ran this case with and without it
# (cases/paper/I-0.164.yaml and I-0.164-novm.yaml). Here each seed settles its own bed and
# runs the flow with virtual mass; the run without it starts from the same settled bed.
# Each run takes one rank (about 10 minutes a run at 12 s of flow here), two at a time.
# It tabulates t_inv and the heights into OUT_DIR/vm.md.
#
# Usage: jobs/virtual-mass-study/run.sh [OUT_DIR] [SEED...]   (default runs/virtual-mass-study, seeds 2 3)
# Environment: FLOW_END (12 s of flow), TUBEBED_BIN, JOBS (2). Resumable: finished runs are
# skipped. Seed 1 is the paper campaign's own pair (runs/paper/I-0.164 and I-0.164-novm).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

out=${1:-runs/virtual-mass-study}
shift || true
seeds=("$@")
[[ ${#seeds[@]} -gt 0 ]] || seeds=(2 3)
python=$(tubebed_python)
tubebed=${TUBEBED_BIN:-$root/build/bin/tubebed}
jobs=${JOBS:-2}
flow_end=${FLOW_END:-12}
mkdir -p "$out"

run_one() { # name case [--from DIR] options...
  local name=$1 case_file=$2
  shift 2
  local dir=$out/$name
  [[ -f "$dir/DONE" ]] && return 0
  rm -rf "$dir"
  if mpirun -n 1 "$tubebed" run "$case_file" -o "$dir" --set time.end="$flow_end" "$@" \
    >"$out/$name.txt" 2>&1; then
    touch "$dir/DONE"
    echo "virtual-mass-study: $name done"
  else
    echo "virtual-mass-study: $name failed (see $out/$name.txt)" >&2
    return 1
  fi
}

# With virtual mass first (each settles its own bed), then without, from those beds.
failed=0
for stage in vm novm; do
  running=0
  for seed in "${seeds[@]}"; do
    if [[ $stage == vm ]]; then
      run_one "I-0.164-s$seed" cases/paper/I-0.164.yaml --set dem.insertion_seed="$seed" &
    else
      run_one "I-0.164-novm-s$seed" cases/paper/I-0.164-novm.yaml \
        --from "$out/I-0.164-s$seed" --set dem.insertion_seed="$seed" &
    fi
    running=$((running + 1))
    if [[ $running -ge $jobs ]]; then
      wait -n || failed=1
      running=$((running - 1))
    fi
  done
  while [[ $running -gt 0 ]]; do
    wait -n || failed=1
    running=$((running - 1))
  done
done

{
  echo "| seed | t_inv with (s) | t_inv without (s) | difference (s) | z_top/D with | z_int/D with | z_top/D without | z_int/D without |"
  echo "|---|---|---|---|---|---|---|---|"
  for seed in "${seeds[@]}"; do
    for name in "I-0.164-s$seed" "I-0.164-novm-s$seed"; do
      if [[ -f "$out/$name/DONE" ]]; then
        "$python" -m postproc inversion "$out/$name" >/dev/null
        "$python" -m postproc heights "$out/$name" >/dev/null
      fi
    done
    "$python" - "$out/I-0.164-s$seed/post" "$out/I-0.164-novm-s$seed/post" "$seed" <<'PY'
import csv, os, sys
def rows(folder, name):
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        return []
    with open(path, encoding="utf-8") as handle:
        return list(csv.DictReader(handle))
values = []
for folder in sys.argv[1:3]:
    # t_inv at the default threshold 0.9 (the table lists 0.8 ... 0.95).
    inv = [r for r in rows(folder, "inversion.csv") if abs(float(r["threshold"]) - 0.9) < 1e-9]
    values.append(float(inv[0]["t_inv_s"]) if inv else float("nan"))
heights = [(rows(f, "heights_summary.csv") or [{}])[0] for f in sys.argv[1:3]]
h = [f"{float(x[k]):.2f}" if x.get(k) else "-" for x in heights for k in ("z_top", "z_int")]
print(f"| {sys.argv[3]} | {values[0]:.2f} | {values[1]:.2f} | {values[0] - values[1]:+.2f} | "
      + " | ".join(h) + " |")
PY
  done
} >"$out/vm.md"
cat "$out/vm.md"
exit $failed
