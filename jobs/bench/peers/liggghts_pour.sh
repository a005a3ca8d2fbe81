#!/bin/bash
# Pours the paper's four beds with LIGGGHTS 3.8 (Debian package `liggghts`) for tubebed's packing
# validation, one rank, three seeds for cases I and IV and one for II and III by default.
# Writes OUTDIR/case<C>_s<seed>/settled.dump and a summary line per run with the heights
# computed by liggghts_heights.py (the definitions of src/dem/bed_metrics.hpp).
# Usage: liggghts_pour.sh [outdir]   env: CASES="I:150:150:800000 ..." SEEDS="0 1 2" DT=1e-6
set -e
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$(mktemp -d)/liggghts_pour}"
mkdir -p "$out"
command -v liggghts >/dev/null || { echo "liggghts not installed (apt-get install liggghts)"; exit 1; }
CASES=${CASES:-"I:150:150:800000 IV:250:250:1100000 II:150:250:1000000 III:250:150:1000000"}
SEEDS=${SEEDS:-"0 1 2"}
DT=${DT:-1e-6}
primes1=(86028121 86028157 86028221); primes2=(67867967 67867979 67867999)   # LIGGGHTS wants primes > 1e4
for c in $CASES; do
  IFS=: read -r name n1 n2 nsettle <<<"$c"
  for seed in $SEEDS; do
    if [[ "$name" == II || "$name" == III ]] && [ "$seed" != 0 ]; then continue; fi
    run="$out/case${name}_s${seed}"; mkdir -p "$run"
    ( cd "$run" && liggghts -in "$here/liggghts_pour.in" -var n1 "$n1" -var n2 "$n2" \
        -var seed1 "${primes1[$seed]}" -var seed2 "${primes2[$seed]}" -var dt "$DT" -var nsettle "$nsettle" \
        -var ntime 0 -var pz 1 -var out settled.dump -log log.liggghts -echo none > screen.txt 2>&1 )
    loop=$(grep "^Loop time" "$run/log.liggghts" | tail -1 | awk '{printf "%.2f", 1e6*$4/$9}')
    echo "liggghts case$name seed=$seed us_per_step_settling=$loop $(python3 "$here/liggghts_heights.py" "$run/settled.dump")" | tee -a "$out/summary.txt"
  done
done
