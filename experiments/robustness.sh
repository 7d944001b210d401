#!/usr/bin/env bash
# Issue 32's measurements on configs/duel-4v2.toml (docs/results.md, "The two-sided game"):
#   train    self-play MADDPG and M3DDPG, seeds 1..10, ROUNDS rounds each (the noise decays
#            over two thirds of them, as the preset's 2000 of 3000), two at a time with one
#            thread each, into runs/robust/{maddpg,m3ddpg}-sS
#   crossplay  the cross-play matrix of those 20 runs and the 5 leagues (with the interceptor,
#            random and the scripted flee evader), EPISODES per cell on the report seed (experiments/seeds.toml)
#   exploit  each run's and league's pursuers and evaders under `pursuit exploit` (plateau rule
#            on evaluations every 100 rounds, a cap of ROUNDS rounds, the final score on 500
#            episodes of the report seed (experiments/seeds.toml)), into runs/robust/exploit/NAME-SIDE
#   league   `pursuit league` (M3DDPG) seeds 1..5 at the self-play runs' total budget (ROUNDS
#            rounds: a ROUNDS/2-round self-play start, then 2 iterations of ROUNDS/8-round best
#            responses per side), into runs/robust/league-sS (the exploit step then takes them)
#   timing   one league iteration at full size (1000-round responses), alone on one core
#   data     the results into docs/results/data/robustness.json (experiments/robust_tables.py)
# Every step skips what is already there. $PURSUIT selects the binary; $NAMES (folder globs
# under the output folder, e.g. "league-s*") limits the exploit step. The larger budget's
# comparison (M3DDPG seeds 1-5 at 3000 rounds against leagues of a 1000-round start and two
# iterations of 500-round responses, exploiters capped at 1000 rounds, no cross-play) is
#   OUT=runs/robust3000 SEEDS=5 ALGOS=m3ddpg LEAGUE_INIT=1000 LEAGUE_EPISODES=500 CAP=1000 \
#     DATA=robustness-3000.json experiments/robustness.sh STEP 3000   (train, league, exploit, data)
#   experiments/robustness.sh STEP [ROUNDS=1000] [EPISODES=200]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${PURSUIT:-${CARGO_TARGET_DIR:-target}/release/pursuit}"
source experiments/seeds.sh
step=${1:?usage: experiments/robustness.sh train|league|exploit|crossplay|timing|data [ROUNDS] [EPISODES]}
rounds=${2:-1000}
episodes=${3:-200}
# The larger budget's comparison sets these (docs/results.md, "The two-sided game"):
out=${OUT:-runs/robust}
seeds=${SEEDS:-10}
algos=${ALGOS:-maddpg m3ddpg}
league_init=${LEAGUE_INIT:-$((rounds / 2))}
league_iterations=${LEAGUE_ITERATIONS:-2}
league_episodes=${LEAGUE_EPISODES:-$((rounds / 8))}
cap=${CAP:-$rounds}
data=${DATA:-robustness.json}
mkdir -p "$out"
export bin rounds episodes out league_init league_iterations league_episodes cap

two_at_a_time() { xargs -P 2 -L 1 bash -c "$1"; }

case "$step" in
train)
  for algo in $algos; do for s in $(seq 1 "$seeds"); do echo "$algo $s"; done; done |
    two_at_a_time '
      dir=$out/$0-s$1
      [ -f "$dir/checkpoint/meta.json" ] && exit 0
      rm -rf "$dir"
      RAYON_NUM_THREADS=1 nice "$bin" train --config configs/duel-4v2.toml --algo $0 --seed $1 \
        --episodes "$rounds" --set train.noise_decay_episodes=$((rounds * 2 / 3)) \
        --out "$dir" > "$dir.log" 2>&1'
  ;;
crossplay)
  args=()
  for r in "$out"/maddpg-s* "$out"/m3ddpg-s* "$out"/league-s*; do
    [ -d "$r" ] && [[ "$r" != *.log ]] && args+=(--run "$r")
  done
  [ -f "$out/crossplay.json" ] ||
    RAYON_NUM_THREADS=1 nice "$bin" crossplay "${args[@]}" --episodes "$episodes" --seed "$REPORT_SEED" \
      --out "$out/crossplay" > /dev/null
  ;;
exploit)
  mkdir -p "$out/exploit"
  for name in $(cd "$out" && ls -d ${NAMES:-maddpg-s* m3ddpg-s* league-s*} 2> /dev/null); do
    r=$out/$name
    [ -d "$r" ] || continue
    for side in pursuers evaders; do echo "$r $side"; done
  done | two_at_a_time '
    dest=$out/exploit/$(basename $0)-$1
    [ -f "$dest/exploit.json" ] && exit 0
    RAYON_NUM_THREADS=1 nice "$bin" exploit --run $0 --side $1 --episodes "$cap" \
      --eval-every 100 --out "$dest" > "$dest.log" 2>&1'
  ;;
league)
  for s in $(seq 1 5); do echo "$s"; done | two_at_a_time '
    dir=$out/league-s$0
    [ -f "$dir/league.jsonl" ] && [ "$(wc -l < "$dir/league.jsonl")" -ge "$league_iterations" ] && exit 0
    RAYON_NUM_THREADS=1 nice "$bin" league --config configs/duel-4v2.toml --algo m3ddpg --seed $0 \
      --iterations "$league_iterations" --init-episodes "$league_init" --episodes "$league_episodes" \
      --out "$dir" > "$dir.log" 2>&1'
  ;;
timing)
  # One full-size iteration (1000-round responses after a 1000-round start), alone on core 1.
  [ -f "$out/timing-league/league.jsonl" ] ||
    taskset -c 1 env RAYON_NUM_THREADS=1 "$bin" league --config configs/duel-4v2.toml --algo m3ddpg \
      --seed 11 --iterations 1 --init-episodes 1000 --episodes 1000 --out "$out/timing-league" \
      > "$out/timing-league.log" 2>&1
  ;;
data)
  python3 experiments/robust_tables.py collect "$out" "$rounds" "$data"
  ;;
*)
  echo "unknown step $step" >&2
  exit 2
  ;;
esac
