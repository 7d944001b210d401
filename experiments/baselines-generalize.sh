#!/usr/bin/env bash
# Random and scripted baselines of the scenarios no preset contains (configs/unseen/*.toml), on
# the learning tables' episodes: 500 per evader strategy, evaluation seed 1000000. One JSON
# line per (scenario, policy, strategy) to stdout:
#   experiments/baselines-generalize.sh > runs/base/generalize.jsonl
set -euo pipefail
cd "$(dirname "$0")/.."
EPISODES=${EPISODES:-500}
for config in configs/unseen/*.toml; do
  name=$(basename "$config" .toml)
  name=${name%%-*}
  for policy in random scripted; do
    "${CARGO_TARGET_DIR:-target}/release/pursuit" eval --config "$config" --policy "$policy" \
      --episodes "$EPISODES" --strategy all --seed 1000000 |
      python3 -c "import json,sys
for line in sys.stdin:
    d = json.loads(line); d['preset'] = '$name'; d['policy'] = '$policy'; print(json.dumps(d))"
  done
done
