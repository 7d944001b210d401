#!/usr/bin/env bash
# How the reward ranks the two scripted interceptors: for each reward setting, each policy's
# mix capture rate and mean global return (the pursuers' summed reward per episode,
# undiscounted) on the same 500 fresh episodes (the development seed of experiments/seeds.toml). A learner maximises the
# return, so a policy that captures more but earns less is one the reward steers away from.
#   experiments/reward-ranking.sh PRESET [EPISODES]
set -euo pipefail
cd "$(dirname "$0")/.."
PROVENANCE=- source experiments/seeds.sh # a choice: the development seed, no data file
preset=$1 episodes=${2:-500}
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
settings=(
  ""
  "--set reward.distance_weight=0.3"
  "--set reward.distance_weight=0.1"
  "--set reward.capture_credit=team"
  "--set reward.capture_credit=team --set reward.distance_weight=0.1"
  "--set reward.evader_exit_penalty=60"
  "--set reward.distance_weight=0 --set reward.alignment_weight=0 --set reward.team_bonus=0 --set reward.danger_penalty=0"
)
for sets in "${settings[@]}"; do
  for policy in scripted scripted-exit-aware; do
    # shellcheck disable=SC2086
    $bin eval --policy "$policy" --config "configs/$preset.toml" --strategy mix \
      --episodes "$episodes" --seed "$DEV_SEED" $sets |
      python3 -c "import json, sys
stats = json.load(sys.stdin)
print(json.dumps({'policy': '$policy', 'rewards': '$sets' or 'preset',
                  'capture_rate': stats['capture_rate'], 'mean_return': round(stats['mean_return'], 1)}))"
  done
done
