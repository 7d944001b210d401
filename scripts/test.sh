#!/usr/bin/env bash
# The whole test suite: the Rust workspace, then the Python package (built into .venv by
# scripts/python-env.sh) with pytest, including PettingZoo's own API, seed and render tests
# and the Stable-Baselines3, RLlib and Ray Tune smoke tests, the layout check and the results
# tables' check. Extra arguments go to pytest;
# CARGO_FLAGS to cargo test.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace ${CARGO_FLAGS:-}
scripts/python-env.sh
# The Python parity tests compare against the binary `cargo test` just built, in cargo's
# target directory (CARGO_TARGET_DIR when set, relative paths taken from here as cargo does).
target_dir=${CARGO_TARGET_DIR:-target}
[[ $target_dir = /* ]] || target_dir="$PWD/$target_dir"
python3 scripts/layout-check.py
# Every rendered results table against the raw results it is made from (docs/results/data/).
python3 experiments/test_results_tables.py
python3 experiments/results_tables.py --check
PURSUIT_BIN="$target_dir/debug/pursuit" .venv/bin/python -m pytest -q crates/py/tests "$@"
