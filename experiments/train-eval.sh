#!/usr/bin/env bash
# Trains one run and evaluates it on fresh episodes: 500 per evader strategy, evaluation
# seed 1000000 (never used in training or by the periodic evaluation).
#   experiments/train-eval.sh OUT PRESET ALGO SEED [CORE] [--set KEY=VALUE ...]
# CORE pins the run to one core with taskset (one thread); results go to OUT/eval.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1 preset=$2 algo=$3 seed=$4
shift 4
pin=()
if [ $# -gt 0 ] && [[ $1 != --* ]]; then pin=(taskset -c "$1"); shift; fi
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
EPISODES=${EPISODES:-500}
if ! [ -f "$out/eval.jsonl" ]; then
  [ -d "$out/checkpoint" ] || { rm -rf "$out"; "${pin[@]}" $bin train --config "configs/$preset.toml" --algo "$algo" --seed "$seed" --out "$out" "$@" > "$out.train.json"; }
  "${pin[@]}" $bin eval --run "$out" --episodes "$EPISODES" --strategy all --seed 1000000 \
    --out "$out/eval.jsonl" > /dev/null
fi
