#!/usr/bin/env bash
# Random and scripted baselines of the scenarios no preset contains (g1, g2, g3 of
# scripts/experiment-jobs.sh), on the learning tables' episodes: 500 per evader strategy,
# evaluation seed 1000000. One JSON line per (scenario, policy, strategy) to stdout:
#   scripts/baselines-generalize.sh > runs/base/generalize.jsonl
set -euo pipefail
cd "$(dirname "$0")/.."
EPISODES=${EPISODES:-500}
eval "$(grep -E '^G[123]=' scripts/experiment-jobs.sh)"
for spec in "g1 paper-4v2-inward $G1" "g2 paper-4v2-inward $G2" "g3 paper-4v2 $G3"; do
  read -r name preset overrides <<< "$spec"
  for policy in random scripted; do
    for s in straight curve intelligent mix; do
      # shellcheck disable=SC2086
      ./target/release/pursuit eval --config "configs/$preset.toml" --policy "$policy" \
        --episodes "$EPISODES" --strategy "$s" --seed 1000000 $overrides |
        python3 -c "import json,sys; d=json.load(sys.stdin); d['preset']='$name'; d['policy']='$policy'; print(json.dumps(d))"
    done
  done
done
