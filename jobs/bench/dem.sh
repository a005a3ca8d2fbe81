#!/usr/bin/env bash
# DEM benchmark and packing validation, tubebed against LIGGGHTS 3.8 (Debian package
# `liggghts`) on the same particles, materials and step, in one call.
#   dem.sh speed   (default) settled case I and IV beds (300 and 500 particles, the paper's E,
#                  Δt = 1e-6 s, buoyancy-reduced gravity and stand-in drag) and a bed of 50 000
#                  (25 000 of each species, poured the same way into a tube ten times as wide,
#                  254 mm: as tall as case IV's), on 1 and 2 ranks; time per step and per
#                  particle-step in the fastest of WINDOWS windows of each run and over whole
#                  runs, best of REPEATS; last line:
#                  "dem speed-up vs LIGGGHTS: X× (1 rank), Y× (2 ranks)" (the 300- and 500-particle
#                  beds, geometric mean of the two, fastest windows).
#   dem.sh pack    pours the paper's four beds with both codes (tubebed seeds 1-3, LIGGGHTS
#                  seeds 0-2; II and III one seed each) and prints z_top/D, z_int/D and the solid
#                  fraction by the definitions of src/dem/bed_metrics.hpp, means and scatter, and
#                  the time per step of the pours (a moving bed, 1 rank) with its ratio.
# Environment: BUILD_DIR (default build-bench), REPEATS (3), WINDOWS (5), STEPS_SMALL (20000),
# STEPS_LARGE (500), SKIP_PEER=1 (tubebed only), WORK (scratch folder, default a temp dir; the
# settled beds in it are reused: the large one takes about 40 minutes to pour on 2 ranks).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh
mode=${1:-speed}
build=${BUILD_DIR:-build-bench}
repeats=${REPEATS:-3}
windows=${WINDOWS:-5}
steps_small=${STEPS_SMALL:-20000}
steps_large=${STEPS_LARGE:-500}
peers=$root/jobs/bench/peers
work=${WORK:-$(mktemp -d)}
mkdir -p "$work"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTUBEBED_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j "${JOBS:-2}" --target tubebed-dem-tool >/dev/null
tool=$root/$build/bin/tubebed-dem-tool
have_peer=1
if [ "${SKIP_PEER:-0}" = 1 ] || ! command -v liggghts >/dev/null; then have_peer=0; fi
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" | head -1; }
best() { sort -g | head -1; }

echo "== tubebed DEM $mode, $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc --all) cores, load $(cut -d' ' -f1-3 /proc/loadavg) =="

if [ "$mode" = pack ]; then
    for c in I:150:150:800000 II:150:250:1000000 III:250:150:1000000 IV:250:250:1100000; do
        IFS=: read -r name n1 n2 nsettle <<<"$c"
        seeds="1 2 3"; lseeds="0 1 2"
        if [ "$name" = II ] || [ "$name" = III ]; then seeds=1; lseeds=0; fi
        for s in $seeds; do
            "$tool" pack "$name" "$s" "$work/tubebed_case${name}_s$s.dump" 1 1e-6 | tee -a "$work/pack.txt"
        done
        if [ $have_peer = 1 ]; then
            CASES="$name:$n1:$n2:$nsettle" SEEDS="$lseeds" "$peers/liggghts_pour.sh" "$work/liggghts" \
                | tee -a "$work/pack.txt"
        fi
    done
    python3 - "$work/pack.txt" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) < 2: continue
    key = (f[0], f[1].replace('case', ''))
    vals = dict(re.findall(r'(\S+)=(\S+)', line))
    rows.setdefault(key, []).append(vals)
exp = {'I': (3.7, 1.2), 'II': (4.5, 2.0), 'III': (5.3, 1.2), 'IV': (6.1, 2.0)}
print('\n| case | code | seeds | z_top,A/D | z_int,A/D | z_top,B/D | z_int,B/D | phi_bed | experiment z_top/z_int |')
print('|---|---|---|---|---|---|---|---|---|')
means = {}
for (code, case), runs in sorted(rows.items(), key=lambda kv: (kv[0][1], kv[0][0])):
    cells = []
    for k in ('zA_top/D', 'zA_int/D', 'zB_top/D', 'zB_int/D', 'phi_bed'):
        v = [float(r[k]) for r in runs]
        m = statistics.mean(v); means[(code, case, k)] = m
        cells.append('%.3f' % m + (' ± %.3f' % statistics.stdev(v) if len(v) > 1 else ''))
    print('| %s | %s | %d | %s | %s / %s |' % (case, code, len(runs), ' | '.join(cells), *exp[case]))
# The pours as a speed test of a moving bed (insertion, fall and settling, 1 rank): wall µs a
# step over the whole pour, mean over the seeds.
print('\n| case | tubebed µs/step (pour) | LIGGGHTS µs/step (pour) | ratio |')
print('|---|---|---|---|')
for case in ('I', 'II', 'III', 'IV'):
    speed = {}
    for code in ('tubebed', 'liggghts'):
        v = [float(r['us_per_step_settling']) for r in rows.get((code, case), [])
             if 'us_per_step_settling' in r]
        speed[code] = statistics.mean(v) if v else None
    if speed['tubebed'] is None:
        continue
    peer = speed['liggghts']
    print('| %s | %.2f | %s | %s |' % (case, speed['tubebed'], '%.2f' % peer if peer else '-',
                                       '%.2f' % (peer / speed['tubebed']) if peer else '-'))
print()
for case in ('I', 'II', 'III', 'IV'):
    if ('tubebed', case, 'zA_top/D') in means and ('liggghts', case, 'zA_top/D') in means:
        d = ['%s %+.2f%%' % (k, 100 * (means[('tubebed', case, k)] / means[('liggghts', case, k)] - 1))
             for k in ('zA_top/D', 'zA_int/D', 'phi_bed')]
        print('case %s tubebed vs LIGGGHTS (means): %s' % (case, ', '.join(d)))
PY
    exit 0
fi

# ---- speed ----
for name in I IV; do
    dump=$work/settled_case$name.dump
    [ -f "$dump" ] || "$tool" pack "$name" 1 "$dump" 1 1e-6 >/dev/null
done
# The large bed: poured into a tube ten times as wide for 0.25 s, then settled twice for 0.1 s
# from rest, each stage on slabs cut anew by particle count (a pour's slabs, cut while the beads
# still fall, leave one rank most of the bed). A long column of copies of the case IV bed in the
# paper's tube, the large bed before, kept falling and loosening: jobs/bench/README.md.
large=$work/poured_wide_D254_50000.dump
if [ ! -f "$large" ]; then
    mpiexec -n 2 "$tool" pour 0.254 25000 25000 1 "$work/wide_stage1.dump" 0.25 | tail -1
    mpiexec -n 2 "$tool" stack 100000 "$work/wide_stage2.dump" "$work/wide_stage1.dump" | tail -1
    mpiexec -n 2 "$tool" stack 100000 "$large" "$work/wide_stage2.dump" | tail -1
fi
declare -A ours theirs ours_cpu theirs_cpu ours_window theirs_window
run_case() { # label dump steps
    # The two codes alternate, one run each per repeat, so that a slower spell of the machine
    # falls on both and their ratio holds.
    local label=$1 dump=$2 steps=$3 np
    for np in 1 2; do
        local t=() l=() tc=() lc=() t_window=() l_window=() top radius base=0
        local warm=$((steps / 10 < 2000 ? steps / 10 : 2000))
        lig() { # nsteps -> CPU seconds of the whole run (all ranks), log in lig_$label.log
            (cd "$work" && /usr/bin/time -f "%U %S" -o "$work/lig.time" mpiexec -n "$np" liggghts \
                -in "$peers/liggghts_bench.in" -var data "bed_$label.data" -var top "$top" -var radius "$radius" \
                -var pz "$np" -var dt 1e-6 -var warm "$warm" -var nsteps "$1" -var windows "$windows" \
                -log "lig_$label.log" -echo none >/dev/null 2>&1)
            awk '{print $1 + $2}' "$work/lig.time"
        }
        if [ $have_peer = 1 ]; then
            read -r top radius < <(python3 "$peers/liggghts_data.py" "$dump" "$work/bed_$label.data")
            # CPU time of set-up and warm-up alone, subtracted from the timed runs below.
            base=$(lig 0)
        fi
        for _ in $(seq "$repeats"); do
            line=$(mpiexec -n "$np" "$tool" bench "$dump" "$steps" 1e-6 "$windows")
            echo "tubebed $label np=$np $line"
            t+=("$(echo "$line" | field us_per_step)")
            tc+=("$(echo "$line" | field cpu_us_per_step)")
            t_window+=("$(echo "$line" | field best_window_us_per_step)")
            if [ $have_peer = 1 ]; then
                cpu=$(lig "$steps")
                # The first "Loop time" is the warm-up's, then one per window.
                loops=$(grep '^Loop time' "$work/lig_$label.log" | tail -n +2)
                us=$(echo "$loops" | awk '{t += $4; n += $9} END {printf "%.3f", 1e6*t/n}')
                us_window=$(echo "$loops" | awk '{printf "%.3f\n", 1e6*$4/$9}' | best)
                atoms=$(echo "$loops" | tail -1 | awk '{print $12}')
                cpu_us=$(python3 -c "print('%.3f' % (1e6 * ($cpu - $base) / $steps / $np))")
                echo "liggghts $label np=$np atoms=$atoms us_per_step=$us cpu_us_per_step=$cpu_us best_window_us_per_step=$us_window"
                l+=("$us")
                lc+=("$cpu_us")
                l_window+=("$us_window")
            fi
        done
        ours[$label,$np]=$(printf '%s\n' "${t[@]}" | best)
        ours_cpu[$label,$np]=$(printf '%s\n' "${tc[@]}" | best)
        ours_window[$label,$np]=$(printf '%s\n' "${t_window[@]}" | best)
        if [ $have_peer = 1 ]; then
            theirs_cpu[$label,$np]=$(printf '%s\n' "${lc[@]}" | best)
            theirs[$label,$np]=$(printf '%s\n' "${l[@]}" | best)
            theirs_window[$label,$np]=$(printf '%s\n' "${l_window[@]}" | best)
        fi
    done
}
run_case caseI "$work/settled_caseI.dump" "$steps_small"
run_case caseIV "$work/settled_caseIV.dump" "$steps_small"
run_case wide50k "$large" "$steps_large"

echo
echo "Best of $repeats runs, each timed in $windows windows. Window: the fastest window's time per"
echo "step, which a host whose speed varies disturbs least; run: the whole run's; CPU: the process"
echo "CPU time per step and rank over the whole run (set-up and warm-up subtracted for LIGGGHTS)."
echo "| bed | particles | ranks | tubebed window us/step | tubebed ns/particle-step (window) | LIGGGHTS window us/step | ratio window | tubebed run us/step | LIGGGHTS run us/step | ratio run | tubebed CPU us/step | LIGGGHTS CPU us/step | ratio CPU |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
ratio() { [ -n "$2" ] && python3 -c "print('%.2f' % ($2 / $1))" || echo "-"; }
for label in caseI caseIV wide50k; do
    n=300; [ $label = caseIV ] && n=500; [ $label = wide50k ] && n=50000
    for np in 1 2; do
        ow=${ours_window[$label,$np]}; orun=${ours[$label,$np]}; ocpu=${ours_cpu[$label,$np]}
        tw=${theirs_window[$label,$np]:-}; trun=${theirs[$label,$np]:-}; tcpu=${theirs_cpu[$label,$np]:-}
        echo "| $label | $n | $np | $ow | $(python3 -c "print('%.1f' % (1000 * $ow / $n))") | ${tw:--} | $(ratio "$ow" "$tw") | $orun | ${trun:--} | $(ratio "$orun" "$trun") | $ocpu | ${tcpu:--} | $(ratio "$ocpu" "$tcpu") |"
    done
done
flatness() { python3 -c "print('%.2f' % (($1 / 50000) / ($2 / 500)))"; }
echo "cost per particle-step, 50 000 over 500 particles (1 rank): $(flatness "${ours_window[wide50k,1]}" "${ours_window[caseIV,1]}") (window), $(flatness "${ours[wide50k,1]}" "${ours[caseIV,1]}") (run), $(flatness "${ours_cpu[wide50k,1]}" "${ours_cpu[caseIV,1]}") (CPU)"
if [ $have_peer = 1 ]; then
    gm() { python3 -c "import math; print('%.1f' % math.sqrt($1 / $2 * $3 / $4))"; }
    echo "CPU-time speed-up (1 rank): $(gm "${theirs_cpu[caseI,1]}" "${ours_cpu[caseI,1]}" "${theirs_cpu[caseIV,1]}" "${ours_cpu[caseIV,1]}")×"
    echo "whole-run speed-up: $(gm "${theirs[caseI,1]}" "${ours[caseI,1]}" "${theirs[caseIV,1]}" "${ours[caseIV,1]}")× (1 rank), $(gm "${theirs[caseI,2]}" "${ours[caseI,2]}" "${theirs[caseIV,2]}" "${ours[caseIV,2]}")× (2 ranks)"
    s1=$(gm "${theirs_window[caseI,1]}" "${ours_window[caseI,1]}" "${theirs_window[caseIV,1]}" "${ours_window[caseIV,1]}")
    s2=$(gm "${theirs_window[caseI,2]}" "${ours_window[caseI,2]}" "${theirs_window[caseIV,2]}" "${ours_window[caseIV,2]}")
    echo "dem speed-up vs LIGGGHTS: ${s1}× (1 rank), ${s2}× (2 ranks)"
else
    echo "dem speed-up vs LIGGGHTS: not measured (liggghts not installed or SKIP_PEER=1)"
fi
