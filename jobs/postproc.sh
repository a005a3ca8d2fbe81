#!/usr/bin/env bash
# Post-processes a run folder: python3 -m postproc SUBCOMMAND RUN_DIR [options], with an
# interpreter that has numpy, h5py and matplotlib (${PYTHON:-python3}, else /usr/bin/python3,
# Debian's). Default subcommand: report (every figure and table, and RUN_DIR/post/report.md);
# SUBCOMMAND is any of python3 -m postproc --help's.
# Usage: jobs/postproc.sh RUN_DIR [SUBCOMMAND] [options]
#        jobs/postproc.sh SUBCOMMAND RUN_DIR [options]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

if [[ $# -lt 1 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '2,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 2
fi
# The subcommands postproc itself lists, so that none is mistaken for a run folder.
# shellcheck source=jobs/env.sh
source "$root/jobs/env.sh"
python=$(tubebed_python)
subcommands=" $(cd "$root" && "$python" -c 'import postproc; print(" ".join(postproc.SUBCOMMANDS))') "
if [[ "$subcommands" == *" $1 "* ]]; then
  subcommand=$1
  shift
else
  run_dir=$1
  shift
  subcommand=report
  if [[ $# -gt 0 && "$subcommands" == *" $1 "* ]]; then
    subcommand=$1
    shift
  fi
  set -- "$run_dir" "$@"
fi
# Relative run folders are taken from where the script was called, not from the repository.
args=()
for arg in "$@"; do
  if [[ -d "$arg" ]]; then
    args+=("$(cd "$arg" && pwd)")
  else
    args+=("$arg")
  fi
done
cd "$root"
exec "$python" -m postproc "$subcommand" "${args[@]}"
