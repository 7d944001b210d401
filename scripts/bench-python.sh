#!/usr/bin/env bash
# The Python package's speed, side by side in one process: parallel_env against mpe2's
# simple_tag_v3 (4 adversaries, 2 good agents) and vector_env with 1024 envs on one thread.
# Prints one line per repeat, then the ranges as JSON, also written to
# docs/results/data/speed-python.json with the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/python-env.sh bench
out=$(mktemp)
.venv/bin/python crates/py/bench/bench_envs.py "$@" | tee "$out"
# The last line (the ranges), with the machine, for docs/results.md's speed comparisons.
tail -n 1 "$out" | python3 scripts/speed_record.py python
rm -f "$out"
