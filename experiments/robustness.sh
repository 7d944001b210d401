#!/usr/bin/env bash
# Issue 32's measurements on configs/duel-4v2.toml (docs/results.md, "The two-sided game"):
#   train    self-play MADDPG and M3DDPG, seeds 1..10, ROUNDS rounds each (the noise decays
#            over two thirds of them, as the preset's 2000 of 3000), two at a time with one
#            thread each, into runs/robust/{maddpg,m3ddpg}-sS
#   crossplay  the cross-play matrix of those 20 runs (with the interceptor, random and the
#            scripted flee evader), EPISODES per cell on seed 1000000
#   exploit  each run's pursuers and evaders under `pursuit exploit` (plateau rule, a cap of
#            ROUNDS rounds, the final score on 500 episodes of seed 1000000)
#   league   `pursuit league` seeds 1..5 at the self-play runs' total budget (ROUNDS rounds:
#            a ROUNDS/2-round self-play start, then 2 iterations of ROUNDS/8-round best
#            responses per side), into runs/robust/league-sS, then exploit each league's sides
#   data     the results into docs/results/data/robustness.jsonl and robust-crossplay.json
# Every step skips what is already there. $PURSUIT selects the binary.
#   experiments/robustness.sh STEP [ROUNDS=1000] [EPISODES=200]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${PURSUIT:-${CARGO_TARGET_DIR:-target}/release/pursuit}"
step=${1:?usage: experiments/robustness.sh train|crossplay|exploit|league|data [ROUNDS] [EPISODES]}
rounds=${2:-1000}
episodes=${3:-200}
out=runs/robust
mkdir -p "$out"
export bin rounds episodes out

two_at_a_time() { xargs -P 2 -L 1 bash -c "$1"; }

case "$step" in
train)
  for algo in maddpg m3ddpg; do for s in $(seq 1 10); do echo "$algo $s"; done; done |
    two_at_a_time '
      dir=$out/$0-s$1
      [ -f "$dir/checkpoint/meta.json" ] && exit 0
      rm -rf "$dir"
      RAYON_NUM_THREADS=1 nice "$bin" train --config configs/duel-4v2.toml --algo $0 --seed $1 \
        --episodes "$rounds" --set train.noise_decay_episodes=$((rounds * 2 / 3)) \
        --out "$dir" > "$dir.log" 2>&1'
  ;;
*)
  echo "unknown step $step" >&2
  exit 2
  ;;
esac
