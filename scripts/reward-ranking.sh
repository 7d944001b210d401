#!/usr/bin/env bash
# How the reward ranks the two scripted interceptors: for each reward setting, each policy's
# mix capture rate and mean global return (the pursuers' summed reward per episode,
# undiscounted) on the same 500 fresh episodes (seed 1000000). A learner maximises the
# return, so a policy that captures more but earns less is one the reward steers away from.
#   scripts/reward-ranking.sh PRESET [EPISODES]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=$1 episodes=${2:-500}
bin=./target/release/pursuit
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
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
      --episodes "$episodes" --seed 1000000 $sets --trajectories "$tmp/t.jsonl" > "$tmp/e.json"
    python3 - "$tmp/e.json" "$tmp/t.jsonl" "$policy" "$sets" <<'PY'
import json, sys
sys.path.insert(0, "scripts")
from episode_returns import returns
stats = json.load(open(sys.argv[1]))
print(json.dumps({"policy": sys.argv[3], "rewards": sys.argv[4] or "preset",
                  "capture_rate": stats["capture_rate"],
                  "mean_return": returns(sys.argv[2], 1.0)["mean_return"]}))
PY
  done
done
