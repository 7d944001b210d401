#!/usr/bin/env bash
# The Python package's speed, side by side in one process: parallel_env against mpe2's
# simple_tag_v3 (4 adversaries, 2 good agents) and vector_env with 1024 envs on one thread.
# Prints one line per repeat, then the ranges as JSON, also written to
# docs/results/data/speed-python.json with the machine.
#   scripts/bench-python.sh --swarm [--repeats N]: instead, parallel_env and vector_env on
#   the swarm presets (crates/py/bench/bench_swarm.py), written to
#   docs/results/data/swarm-python.jsonl after a line naming the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
# docs/results/data/ only with PURSUIT_RECORD=1 (scripts/speed_record.py).
data_dir=$(python3 scripts/speed_record.py --dir)
scripts/python-env.sh bench
if [[ ${1:-} == --swarm ]]; then
  shift
  out=$(mktemp)
  .venv/bin/python crates/py/bench/bench_swarm.py "$@" | tee "$out"
  { python3 -c 'import json,sys; sys.path.insert(0,"scripts"); import speed_record; print(json.dumps(speed_record.machine()))'; cat "$out"; } > "$data_dir/swarm-python.jsonl"
  rm -f "$out"
  exit 0
fi
out=$(mktemp)
.venv/bin/python crates/py/bench/bench_envs.py "$@" | tee "$out"
# The last line (the ranges), with the machine, for docs/results.md's speed comparisons.
tail -n 1 "$out" | python3 scripts/speed_record.py python
rm -f "$out"
