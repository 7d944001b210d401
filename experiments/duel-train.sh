#!/usr/bin/env bash
# The two-sided game's runs: MADDPG and M3DDPG on configs/duel-4v2.toml with their defaults,
# seeds 1..K, two at a time with one thread each, into runs/duel/{maddpg,m3ddpg}-sS.
#   experiments/duel-train.sh [K=3]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${CARGO_TARGET_DIR:-target}/release/pursuit"
seeds=${1:-3}
mkdir -p runs/duel
jobs=()
for algo in maddpg m3ddpg; do
  for s in $(seq 1 "$seeds"); do
    jobs+=("$algo $s")
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P 2 -L 1 bash -c '
  out=runs/duel/$0-s$1
  [ -f "$out/checkpoint/meta.json" ] && exit 0
  rm -rf "$out"
  RAYON_NUM_THREADS=1 nice '"$bin"' train --config configs/duel-4v2.toml --algo $0 --seed $1 --out "$out" > "$out.log" 2>&1'
