#!/usr/bin/env bash
# The Python package's speed, side by side in one process: parallel_env against mpe2's
# simple_tag_v3 (4 adversaries, 2 good agents) and vector_env with 1024 envs on one thread.
# Prints one line per repeat, then the ranges as JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/python-env.sh bench
.venv/bin/python crates/py/bench/bench_envs.py "$@"
