#!/usr/bin/env bash
# Runs a command and passes only if it exits with status 0 and printed PATTERN (a run's
# "100.0 %"): ctest's PASS_REGULAR_EXPRESSION alone ignores the exit status, so a run that
# printed the pattern and then crashed would pass.
# Usage: expect_finished.sh PATTERN COMMAND [ARG...]
set -uo pipefail
pattern=$1
shift
output=$("$@" 2>&1)
status=$?
printf '%s\n' "$output"
if [[ $status -ne 0 ]]; then
  echo "FAIL: exit status $status"
  exit 1
fi
if ! grep -qF -- "$pattern" <<<"$output"; then
  echo "FAIL: the output holds no '$pattern'"
  exit 1
fi
