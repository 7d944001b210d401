#!/usr/bin/env bash
# The kill tests, over and over: `kill_resume` (kills at random moments after the first
# checkpoint) and `kill_early` (kills at fixed delays in the first milliseconds), for every
# learner and for a league and an exploit, RUNS times in a row (default 20); stops at the first
# failure. Not part of CI (about a minute a round here); run it after touching how a folder
# is written or resumed.
#   scripts/kill-tests.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-20}
if cargo nextest --version > /dev/null 2>&1; then
  cargo nextest run -p pursuit-cli --no-run --locked
  run() { cargo nextest run -p pursuit-cli --locked --no-fail-fast --test kill_resume --test kill_early --status-level fail; }
else
  cargo test -p pursuit-cli --no-run --locked
  run() { cargo test -p pursuit-cli --locked --test kill_resume --test kill_early -q; }
fi
for i in $(seq 1 "$runs"); do
  start=$(date +%s)
  if ! run > /tmp/pursuit-kill-tests.log 2>&1; then
    cat /tmp/pursuit-kill-tests.log
    echo "kill tests: round $i of $runs failed" >&2
    exit 1
  fi
  echo "kill tests: round $i of $runs passed ($(( $(date +%s) - start )) s)"
done
echo "kill tests: all $runs rounds passed"
