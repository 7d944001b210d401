#!/usr/bin/env bash
# The whole test suite: the Rust workspace, then the Python package (built into .venv by
# scripts/python-env.sh) with pytest, including PettingZoo's own API, seed and render tests
# and the Stable-Baselines3, RLlib and Ray Tune smoke tests, the layout check and the results
# tables' check. Extra arguments go to pytest;
# CARGO_FLAGS to cargo. With cargo-nextest installed the Rust tests run through it (every
# test binary at once: about 1.5 minutes here where `cargo test` takes about 7), then the
# doctests, which nextest does not run; without it, `cargo test --workspace`.
set -euo pipefail
cd "$(dirname "$0")/.."
if cargo nextest --version > /dev/null 2>&1; then
  cargo nextest run --workspace --no-fail-fast ${CARGO_FLAGS:-}
  cargo test --workspace --doc ${CARGO_FLAGS:-}
else
  cargo test --workspace ${CARGO_FLAGS:-}
fi
scripts/python-env.sh
# The Python parity tests compare against the binary `cargo test` just built, in cargo's
# target directory (CARGO_TARGET_DIR when set, relative paths taken from here as cargo does).
target_dir=${CARGO_TARGET_DIR:-target}
[[ $target_dir = /* ]] || target_dir="$PWD/$target_dir"
python3 scripts/layout-check.py
# Every rendered results table against the raw results it is made from (docs/results/data/).
python3 experiments/test_results_tables.py
python3 experiments/test_stats.py
python3 experiments/results_tables.py --check
PURSUIT_BIN="$target_dir/debug/pursuit" .venv/bin/python -m pytest -q crates/py/tests "$@"
