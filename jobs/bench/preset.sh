#!/usr/bin/env bash
# A preset's whole run, timed: one paper case with a preset of cases/presets/ as its last base,
# settling and flow, on N ranks, then its heights against the experiment. Prints the wall time
# of the whole run (start-up included), the flow stage's wall and CPU seconds per simulated
# second (monitor.csv), the load average around it, and `postproc compare`'s table.
# Usage: jobs/bench/preset.sh [PRESET] [CASE] [RANKS]   (default: fast II-0.164 2)
#   PRESET none: the paper's own settings (the case file as it is), e.g. the coupled issue's
#   whole case II: END=21 jobs/bench/preset.sh none II-0.137 2
# Environment: BUILD_DIR (default build), OUT (default runs/bench/preset-PRESET-CASE-RANKS),
# END (simulated seconds of flow, default the case's time.end).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh
preset=${1:-fast} case_name=${2:-II-0.164} ranks=${3:-2}
build=${BUILD_DIR:-build}
out=${OUT:-runs/bench/preset-$preset-$case_name-$ranks}
[[ "$preset" == none || -f "cases/presets/$preset.yaml" ]] ||
  { echo "preset.sh: no cases/presets/$preset.yaml (or none)" >&2; exit 2; }
[[ -f "cases/paper/$case_name.yaml" ]] || { echo "preset.sh: no cases/paper/$case_name.yaml" >&2; exit 2; }
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j 2 --target tubebed >/dev/null
rm -rf "$out" && mkdir -p "$out"
if [[ "$preset" == none ]]; then
  printf 'base: %s\nname: %s\n' "$root/cases/paper/$case_name.yaml" "$case_name" \
    >"$out/case-file.yaml"
else
  printf 'base: [%s, %s]\nname: %s-%s\n' "$root/cases/paper/$case_name.yaml" \
    "$root/cases/presets/$preset.yaml" "$case_name" "$preset" >"$out/case-file.yaml"
fi
end_args=()
[[ -n "${END:-}" ]] && end_args=(--set "time.end=$END")
echo "== preset $preset on $case_name, $ranks ranks, $(date -u '+%Y-%m-%d %H:%M UTC') =="
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s.%N)
# --bind-to none: several of these side by side would otherwise share core 0.
mpiexec --bind-to none -n "$ranks" "$build/bin/tubebed" run "$out/case-file.yaml" -o "$out/run" \
  "${end_args[@]}" >"$out/stdout.txt" 2>&1
wall=$(echo "$(date +%s.%N) - $start" | bc)
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
python=$(tubebed_python)
"$python" - "$out/run/monitor.csv" "$wall" <<'PY'
import sys
sys.path.insert(0, ".")
from postproc.runio import read_monitor
m = read_monitor(sys.argv[1])
t = m["time"][-1] - m["time"][0]
per_second = (m["wall_time"][-1] - m["wall_time"][0]) / t
cpu = (m["cpu_time"][-1] - m["cpu_time"][0]) / t
print(f"whole run: {float(sys.argv[2]):.0f} s of wall time for {m['time'][-1]:.1f} s of flow; "
      f"flow stage: {per_second:.2f} wall s and {cpu:.2f} CPU s per simulated second")
PY
"$python" -m postproc compare "$out/run" --out "$out/post" >/dev/null
cat "$out/post/compare.md"
