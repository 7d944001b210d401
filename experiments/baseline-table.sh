#!/usr/bin/env bash
# Prints the baseline table of docs/defaults.md: every preset x evader strategy x baseline
# policy, 200 evaluation episodes, seed 0.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
for preset in paper-2v2 paper-4v2 paper-2v2-inward paper-4v2-inward; do
  for strategy in straight curve intelligent mix; do
    for policy in scripted random; do
      "${CARGO_TARGET_DIR:-target}/release/pursuit" eval --config "configs/$preset.toml" --policy "$policy" \
        --strategy "$strategy" --episodes 200 --seed 0 |
        python3 -c "import json, sys
d = json.load(sys.stdin); m = d['mean_steps_to_success']
print('| $preset | $strategy | $policy | %.3f | %.3f | %.3f | %.3f | %s |' % (d['success_rate'], d['capture_rate'], d['failure_rate'], d['truncated_rate'], '%.0f' % m if m else '-'))"
    done
  done
done
