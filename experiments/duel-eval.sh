#!/usr/bin/env bash
# The two-sided game's measurements on the runs of duel-train.sh: the cross-play matrix of
# every run's pursuers against every run's evaders (with the scripted interceptor, random and
# the scripted manoeuvres), 500 episodes of seed 1000000 per cell, into runs/duel/crossplay.*;
# then the worst case of each run's pursuers and evaders, `pursuit exploit` with a fresh
# opponent (EVADERS rounds of fresh pursuers against the frozen evaders, PURSUERS rounds of
# fresh evaders against the frozen pursuers), two at a time with one thread each, into
# runs/duel/exploit/RUN-SIDE/exploit.json.
#   experiments/duel-eval.sh [EVADERS=600] [PURSUERS=3000]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${CARGO_TARGET_DIR:-target}/release/pursuit"
against_evaders=${1:-600}
against_pursuers=${2:-3000}
runs=(runs/duel/maddpg-s? runs/duel/m3ddpg-s?)
args=()
for r in "${runs[@]}"; do args+=(--run "$r"); done
[ -f runs/duel/crossplay.json ] ||
  "$bin" crossplay "${args[@]}" --episodes 500 --seed 1000000 --out runs/duel/crossplay > /dev/null
mkdir -p runs/duel/exploit
for r in "${runs[@]}"; do
  echo "$r evaders $against_evaders"
  echo "$r pursuers $against_pursuers"
done | xargs -P 2 -L 1 bash -c '
  out=runs/duel/exploit/$(basename $0)-$1
  [ -f "$out/exploit.json" ] && exit 0
  rm -rf "$out"
  RAYON_NUM_THREADS=1 nice '"$bin"' exploit --run $0 --side $1 --episodes $2 --out "$out" > "$out.log" 2>&1'
