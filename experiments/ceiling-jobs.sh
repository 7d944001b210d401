#!/usr/bin/env bash
# Issue 30's learner ablation (docs/results.md, "A learner above its teacher"): each method
# tried to end above the planner, as run_jobs.py job lines (OUT PRESET ALGO SEED [--set ..])
# over configs/best/PRESET, seeds 1..SEEDS of every preset. The methods:
#   search-clone            the search's DAgger clone alone (one value-only rollout: the
#                           actor never moves), 8 rounds of 400 episodes
#   search-clone-track      the same with observation.evader_track (the belief's inputs)
#   search-clone-mappo      configs/best's MAPPO from the search's clone, 60 000 episodes
#   track-anchor-mappo      MAPPO from the track clone, with the annealed anchor
#                           (mappo.anchor = 2, to 0 over 100 actor updates)
#   belief-clone-track      the belief planner's clone (deterministic teacher), the track on
#   belief-anchor-mappo     MAPPO from it, with the anchor
# configs/best itself (the planner's clone, then MAPPO) is experiments/results-runs.sh best.
#   experiments/ceiling-jobs.sh [SEEDS] > runs/ceiling/jobs.txt
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-1}
clone="--set train.actor_init=clone-search --set train.clone_rounds=8"
belief="--set train.actor_init=clone-belief-planner --set train.clone_rounds=8"
track="--set observation.evader_track=true"
alone="--set train.episodes=1"
mappo="--set train.episodes=60000"
anchor="--set mappo.anchor=2.0 --set mappo.anchor_updates=100"
for preset in paper-4v2 paper-2v2 paper-4v2-inward; do
  for s in $(seq 1 "$seeds"); do
    echo "runs/ceiling/$preset-search-clone-s$s best/$preset mappo $s $clone $alone"
    echo "runs/ceiling/$preset-search-clone-track-s$s best/$preset mappo $s $clone $track $alone"
    echo "runs/ceiling/$preset-search-clone-mappo-s$s best/$preset mappo $s $clone $mappo"
    echo "runs/ceiling/$preset-track-anchor-mappo-s$s best/$preset mappo $s $clone $track $mappo $anchor"
    echo "runs/ceiling/$preset-belief-clone-track-s$s best/$preset mappo $s $belief $track $alone"
    echo "runs/ceiling/$preset-belief-anchor-mappo-s$s best/$preset mappo $s $belief $track $mappo $anchor"
  done
done
