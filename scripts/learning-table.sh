#!/usr/bin/env bash
# Trains PSO-M3DDPG and M3DDPG on paper-2v2 and paper-4v2 with the presets' 3000 rounds,
# seeds 1-3, evaluates each run against every evader strategy (200 episodes, seed 0) and
# prints the README's results table (mean and min-max over seeds). Runs go to $RUNS
# (default runs/results); finished runs are reused. About 40 minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-runs/results}
cargo build --release --quiet
mkdir -p "$RUNS"
for preset in paper-2v2 paper-4v2; do
  for algo in pso-m3ddpg m3ddpg; do
    for seed in 1 2 3; do
      d="$RUNS/$preset-$algo-s$seed"
      [ -f "$d/eval.jsonl" ] && continue
      [ -d "$d/checkpoint" ] || { rm -rf "$d"; ./target/release/pursuit train --config "configs/$preset.toml" --algo "$algo" --seed "$seed" --out "$d" > "$d.train.json"; }
      for s in straight curve intelligent mix; do
        ./target/release/pursuit eval --run "$d" --episodes 200 --strategy "$s" --seed 0
      done > "$d/eval.jsonl"
    done
  done
done
python3 - "$RUNS" <<'PY'
import json, sys, os
runs = sys.argv[1]
print('| preset | strategy | algorithm | success mean [min, max] | capture mean [min, max] | train wall s (mean) |')
print('|---|---|---|---|---|---|')
for preset in ['paper-2v2', 'paper-4v2']:
    for strategy in ['straight', 'curve', 'intelligent', 'mix']:
        for algo in ['pso-m3ddpg', 'm3ddpg']:
            succ, cap, wall = [], [], []
            for seed in (1, 2, 3):
                d = f'{runs}/{preset}-{algo}-s{seed}'
                for line in open(f'{d}/eval.jsonl'):
                    e = json.loads(line)
                    if e['strategy'] == strategy:
                        succ.append(e['success_rate']); cap.append(e['capture_rate'])
                meta = json.load(open(f'{d}/checkpoint/meta.json'))
                wall.append(meta['wall_s'])
            f = lambda v: '%.3f [%.3f, %.3f]' % (sum(v) / len(v), min(v), max(v))
            print(f'| {preset} | {strategy} | {algo} | {f(succ)} | {f(cap)} | {sum(wall)/len(wall):.0f} |')
PY
