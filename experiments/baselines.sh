#!/usr/bin/env bash
# Random and scripted baselines on the episodes the learning tables use: 500 per evader
# strategy of the report seed (experiments/seeds.toml). One JSON line per (preset, policy, strategy) to stdout.
#   experiments/baselines.sh PRESET [PRESET ...]
set -euo pipefail
cd "$(dirname "$0")/.."
PROVENANCE=- source experiments/seeds.sh # a quick look, outside the data folder
EPISODES=${EPISODES:-500}
for preset in "$@"; do
  for policy in random scripted; do
    "${CARGO_TARGET_DIR:-target}/release/pursuit" eval --config "configs/$preset.toml" --policy "$policy" \
      --episodes "$EPISODES" --strategy all --seed "$REPORT_SEED" |
      python3 -c "import json,sys
for line in sys.stdin:
    d = json.loads(line); d['preset'] = '$preset'; d['policy'] = '$policy'; print(json.dumps(d))"
  done
done
