#!/usr/bin/env bash
# The learner of configs/best/*.toml (docs/training.md, "Past the interceptor"): five training
# seeds per preset, and the paper-4v2 defaults carried over to the four scenarios no preset
# contains (configs/unseen/*.toml: their battlefield, best/paper-4v2's [reward], [train] and
# [mappo]; their budget scaled down by UNSEEN_BUDGET so that a run of the larger scenarios
# fits 10 minutes: the planner's DAgger rounds cost n x m x the episode's length per step).
# Writes the merged configs and the job list:
#   experiments/best-jobs.sh [SEEDS] && experiments/run_jobs.py runs/best/jobs.txt
#   (experiments/results-runs.sh best|best-unseen runs these and renders the tables)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-5}
UNSEEN_BUDGET=${UNSEEN_BUDGET:---set train.clone_rounds=6 --set train.clone_episodes_per_round=200 --set train.episodes=10000}
mkdir -p runs/best/configs
: > runs/best/jobs.txt
for preset in paper-4v2 paper-4v2-inward paper-2v2; do
  for s in $(seq 1 "$seeds"); do
    echo "runs/best/$preset-s$s best/$preset mappo $s" >> runs/best/jobs.txt
  done
done
# An unseen scenario's battlefield with the learner's sections of best/paper-4v2.
learner_sections() { sed -n '/^\[reward\]/,/^\[observation\]/{/^\[observation\]/!p}' configs/best/paper-4v2.toml; sed -n '/^\[train\]/,$p' configs/best/paper-4v2.toml; }
for config in configs/unseen/*.toml; do
  name=$(basename "$config" .toml)
  merged=runs/best/configs/unseen-$name.toml
  {
    echo "# $config's battlefield with configs/best/paper-4v2.toml's [reward], [train] and [mappo]."
    sed -n '1,/^\[reward\]/{/^\[reward\]/!p}' "$config"
    sed -n '/^\[observation\]/,/^\[train\]/{/^\[train\]/!p}' "$config"
    learner_sections
  } > "$merged"
  for s in $(seq 1 3); do
    echo "runs/best/unseen-$name-s$s ../${merged%.toml} mappo $s $UNSEEN_BUDGET" >> runs/best/jobs.txt
  done
done
wc -l < runs/best/jobs.txt
