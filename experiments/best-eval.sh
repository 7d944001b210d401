#!/usr/bin/env bash
# After experiments/best-jobs.sh and run_jobs.py: every run of runs/best again on other fresh
# episodes (seed 2000000, OUT/eval-fresh.jsonl), and the baselines on the same episodes
# (runs/best/baselines.jsonl), 500 episodes per strategy: on the presets the interceptor and
# the planner on both seeds' episodes, on the unseen scenarios the interceptor on seed
# 1000000's (the planner takes minutes per scenario there; its
# 300-episode numbers are in docs/results.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
EPISODES=${EPISODES:-500}
for run in runs/best/${RUNS:-*}-s*/; do
  run=${run%/}
  [ -f "$run/eval-fresh.jsonl" ] || $bin eval --run "$run" --episodes "$EPISODES" --strategy all \
    --seed 2000000 --out "$run/eval-fresh.jsonl" > /dev/null &
  while [ "$(jobs -r | wc -l)" -ge "${WORKERS:-2}" ]; do sleep 1; done
done
wait
mkdir -p runs/best/baselines
configs=(configs/best/paper-4v2.toml configs/best/paper-4v2-inward.toml configs/best/paper-2v2.toml runs/best/configs/unseen-*.toml)
for config in "${configs[@]}"; do
  name=$(basename "$config" .toml)
  one=runs/best/baselines/$name.jsonl
  [ -f "$one" ] && continue
  policies="scripted planner" seeds="1000000 2000000"
  [[ $name = unseen-* ]] && policies=scripted seeds=1000000
  for policy in $policies; do
    for seed in $seeds; do
      $bin eval --config "$config" --policy "$policy" --episodes "$EPISODES" --strategy all --seed "$seed" |
        python3 -c "import json,sys
for line in sys.stdin:
    d = json.loads(line); d.update(preset='$name', policy='$policy', seed=$seed); print(json.dumps(d))"
    done
  done > "$one.partial"
  mv "$one.partial" "$one"
done
cat runs/best/baselines/*.jsonl > runs/best/baselines.jsonl
