#!/usr/bin/env bash
# Makes (or refreshes) the project's Python virtual environment, .venv, and installs the
# `pursuit` package into it from crates/py: pip builds the abi3 wheel with maturin (fetched
# from the package registry into pip's isolated build environment), then installs it with
# its test, pygame, Ray Tune, Stable-Baselines3 and RLlib extras (torch among them: about 5 GB
# and two minutes from the registry). Nothing else is installed by hand.
#   scripts/python-env.sh            # .venv with pursuit[test,human,ray,sb3,rllib]
#   scripts/python-env.sh bench      # also mpe2 1.1.1 (simple_tag_v3) for the benchmark
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
if ! [ -x .venv/bin/python ]; then
  "$python" -m venv .venv
fi
extras="test,human,ray,sb3,rllib"
.venv/bin/python -m pip install --quiet "crates/py[$extras]"
if [ "${1:-}" = bench ]; then
  # 1.1.1 is the last mpe2 with simple_tag_v3, the environment the speed goal names.
  .venv/bin/python -m pip install --quiet "mpe2==1.1.1"
fi
