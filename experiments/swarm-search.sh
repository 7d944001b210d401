#!/usr/bin/env bash
# The search at swarm size (issue 43 item 1) beside the planner and the belief planner: mix
# capture and escape on the same episodes of the report seed, and each policy's time per step
# (one thread, pinned to one core, the policies one after the other on the same core), into
# docs/results/data/swarm-search.jsonl (DATA=DIR elsewhere). About 15 minutes on this machine.
#   experiments/swarm-search.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
source experiments/seeds.sh
data=${DATA:-docs/results/data}
declare -A episodes=([swarm-16v8]=100 [swarm-64v32]=40 [swarm-256v128]=4)
for preset in swarm-16v8 swarm-64v32 swarm-256v128; do
  for policy in planner belief-planner search; do
    start=$(date +%s.%N)
    line=$(RAYON_NUM_THREADS=1 taskset -c 1 "$bin" eval --config "configs/$preset.toml" --policy "$policy" \
      --strategy mix --episodes "${episodes[$preset]}" --seed "$REPORT_SEED" --per-episode)
    end=$(date +%s.%N)
    python3 -c 'import json, os, sys
d = json.loads(sys.argv[1])
wall = float(sys.argv[3]) - float(sys.argv[2])
d.update(preset=sys.argv[4], policy=sys.argv[5], seed=int(os.environ["REPORT_SEED"]), wall_s=round(wall, 2),
         ms_per_step=round(1000 * wall / (d["mean_steps"] * d["episodes"]), 3),
         provenance=json.loads(os.environ["PROVENANCE"]))
print(json.dumps(d, sort_keys=True))' "$line" "$start" "$end" "$preset" "$policy"
  done
done > "$data/swarm-search.jsonl.partial"
mv "$data/swarm-search.jsonl.partial" "$data/swarm-search.jsonl"
