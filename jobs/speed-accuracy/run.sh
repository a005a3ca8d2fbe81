#!/usr/bin/env bash
# The speed-against-accuracy study (issue 8): the points of jobs/speed-accuracy/grid.yaml
# around paper-base.yaml (cases/paper/I-0.164.yaml, 15 s of flow), one setting changed at a time, run here two at a time on
# one rank each, then the presets of cases/presets/ on the same base (presets.sh, into
# OUT_DIR/preset-NAME), then charted by `python3 -m postproc pareto` (pareto.png,
# pareto-axes.png, pareto.md and pareto.csv in the output folder). README.md next to this file
# says what it runs.
#
# Usage: jobs/speed-accuracy/run.sh [--preview] [--chart-only] [OUT_DIR]
#   default: the paper's settings (grid.yaml around paper-base.yaml; about 3 hours here) into
#            runs/speed-accuracy, published to cases/paper/SPEED-ACCURACY.md
#   --preview: the preview settings (preview-grid.yaml around preview-base.yaml, 15 s of flow;
#            about three hours here) into runs/speed-accuracy-preview, published to
#            cases/preview/SPEED-ACCURACY.md
#   --chart-only: run nothing, chart the points finished so far and publish them
#   --reference NAME, --cost wall|core|cpu: passed to `postproc pareto` (default: the costliest
#            point, by wall time)
# Resumable: a point whose folder holds DONE is skipped, an interrupted one continues from
# its checkpoint; run the same command again. The chart is drawn from the points finished so
# far even when some failed (their status is listed).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
# shellcheck source=jobs/env.sh
source jobs/env.sh

base=jobs/speed-accuracy/paper-base.yaml grid=jobs/speed-accuracy/grid.yaml out=runs/speed-accuracy
publish=cases/paper chart_only=0
settings="the paper's settings (jobs/speed-accuracy/paper-base.yaml: cases/paper/I-0.164.yaml, 15 s of flow)"
command=jobs/speed-accuracy/run.sh given_out=''
pareto_args=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --preview)
      base=jobs/speed-accuracy/preview-base.yaml grid=jobs/speed-accuracy/preview-grid.yaml
      out=runs/speed-accuracy-preview publish=cases/preview command+=" --preview"
      settings="the preview settings (jobs/speed-accuracy/preview-base.yaml: cases/preview/quick.yaml over cases/paper/I-0.164.yaml, 15 s of flow)"
      shift ;;
    --chart-only) chart_only=1; shift ;;
    --reference | --cost)
      [[ $# -ge 2 ]] || { echo "run.sh: $1 needs a value" >&2; exit 2; }
      pareto_args+=("$1" "$2") command+=" $1 $2"; shift 2 ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) given_out=$1; shift ;;
  esac
done
# Another folder than the default is charted there, not published.
if [[ -n "$given_out" && "$given_out" != "$out" ]]; then
  out=$given_out publish=
fi
python=$(tubebed_python)
status=0
if [[ $chart_only -eq 0 ]]; then
  "$python" jobs/sweep.py "$base" "$grid" "$out" \
    --one-at-a-time --local -j 2 -n 1 || status=$?
  # Exit status 2: the grid or a case was refused, nothing ran; 1: some point failed or stopped.
  [[ $status -eq 2 ]] && exit 2
  # The presets beside the points: their cost and heights on the same case and machine.
  jobs/speed-accuracy/presets.sh "$base" "$out" || status=1
fi
"$python" -m postproc pareto "$out" "${pareto_args[@]}"
# The committed copy follows the default folder's points (another OUT_DIR is not published).
if [[ -n "$publish" ]]; then
  # The grid's points (points.csv) and how many of them hold DONE; other folders (e.g. a preset
  # run beside them) are charted but not counted.
  points=0 finished=0
  while IFS=, read -r name _; do
    points=$((points + 1))
    [[ -f "$out/$name/DONE" ]] && finished=$((finished + 1))
  done < <(tail -n +2 "$out/points.csv")
  mkdir -p "$publish/figures"
  cp "$out/pareto.png" "$publish/figures/speed-accuracy.png"
  if [[ -f "$out/pareto-axes.png" ]]; then
    cp "$out/pareto-axes.png" "$publish/figures/speed-accuracy-axes.png"
  fi
  {
    echo "# Speed against accuracy at $settings"
    echo
    echo "Written by \`$command\`" \
      "from the points in $out: $finished of $points finished. One setting changed at a time" \
      "from the base ($grid says which and why); the presets drawn from it are in cases/presets/." \
      "A point without a cost of the kind charted (e.g. run before monitor.csv had its cpu_time" \
      "column) is in the table but not on the chart. How the points ran and what their costs" \
      "mean: jobs/speed-accuracy/README.md."
    echo
    echo "![error against cost](figures/speed-accuracy.png)"
    echo
    if [[ -f "$out/pareto-axes.png" ]]; then
      echo "Each axis against its costliest point, in run-to-run standard deviations (the table's last part):"
      echo
      echo "![each axis against its costliest point](figures/speed-accuracy-axes.png)"
      echo
    fi
    sed '1s/^# /## /' "$out/pareto.md"
  } >"$publish/SPEED-ACCURACY.md"
  echo "published: $publish/SPEED-ACCURACY.md ($finished of $points points)"
fi
exit "$status"
