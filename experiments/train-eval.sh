#!/usr/bin/env bash
# Trains one run and evaluates it on fresh episodes: $REPORT_EPISODES (500) per evader
# strategy of the report seed (experiments/seeds.toml; never used in training, by the periodic
# evaluation or by any choice), with each episode's captures kept for the tables' intervals.
#   experiments/train-eval.sh OUT PRESET ALGO SEED [CORE] [--set KEY=VALUE ...]
# CORE pins the run to one core with taskset (one thread); results go to OUT/eval.jsonl, and
# the binary's provenance (experiments/provenance.py) of the training and of the evaluation
# to OUT.train-provenance.json and OUT/eval-provenance.json.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1 preset=$2 algo=$3 seed=$4
shift 4
pin=()
if [ $# -gt 0 ] && [[ $1 != --* ]]; then pin=(taskset -c "$1"); shift; fi
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
source experiments/seeds.sh
EPISODES=${EPISODES:-$REPORT_EPISODES}
if ! [ -f "$out/eval.jsonl" ]; then
  if ! [ -d "$out/checkpoint" ]; then
    rm -rf "$out"
    echo "$PROVENANCE" > "$out.train-provenance.json"
    "${pin[@]}" $bin train --config "configs/$preset.toml" --algo "$algo" --seed "$seed" --out "$out" "$@" > "$out.train.json"
  fi
  echo "$PROVENANCE" > "$out/eval-provenance.json"
  "${pin[@]}" $bin eval --run "$out" --episodes "$EPISODES" --strategy all --seed "$REPORT_SEED" --per-episode \
    --out "$out/eval.jsonl" > /dev/null
fi
