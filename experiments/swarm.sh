#!/usr/bin/env bash
# The swarm measurements (docs/results.md, "Swarms"; issue 31), each step writing one data file
# under docs/results/data/ that experiments/results_tables.py renders:
#   bench      swarm-bench.jsonl: `pursuit bench env --scaling --keep-density` from 4v2 to
#              1024v512 on swarm-16v8's settings, one thread, REPEATS times
#   baselines  swarm-baselines.jsonl: random, the interceptor and the planner on every swarm
#              preset (the interceptor also with the exact reallocation), with wall times
#   transfer   swarm-transfer.jsonl: configs/swarm-16v8.toml's learner, SEEDS training seeds,
#              each run flown on every swarm preset without retraining
#   direct     the same file: configs/swarm-64v32.toml's learner trained at 64v32 itself on
#              one core (its budget set to end within ten minutes), flown on swarm-64v32
# Evaluation episodes are the report seed (experiments/seeds.toml)'s (no training or periodic evaluation uses them):
# 200 at 16v8, 100 at 64v32, 50 at 256v128 (each has m evaders, so each rate is over 8 x 200,
# 32 x 100 and 128 x 50 evaders). Runs go to runs/swarm/, two jobs at a time, one core each.
#   experiments/swarm.sh [bench|baselines|transfer|direct|all] [SEEDS] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
step=${1:-all} seeds=${2:-3} repeats=${3:-3}
cargo build --release --locked --quiet -p pursuit-cli
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
source experiments/seeds.sh
data=docs/results/data
mkdir -p runs/swarm
declare -A episodes=([swarm-16v8]=200 [swarm-64v32]=100 [swarm-256v128]=50)
presets="swarm-16v8 swarm-64v32 swarm-256v128"

# One evaluation line with what was evaluated and the wall seconds: LABELS_JSON CMD...
timed_eval() {
  local labels=$1
  shift
  local start end
  start=$(date +%s.%N)
  local line
  line=$("$@" | tail -1)
  end=$(date +%s.%N)
  python3 -c 'import json,os,sys; d=json.loads(sys.argv[1]); d.update(json.loads(sys.argv[2])); d["wall_s"]=round(float(sys.argv[4])-float(sys.argv[3]),2); d["provenance"]=json.loads(os.environ["PROVENANCE"]); print(json.dumps(d, sort_keys=True))' \
    "$line" "$labels" "$start" "$end"
}

if [[ $step == bench || $step == all ]]; then
  out=$(mktemp)
  for r in $(seq "$repeats"); do
    taskset -c 0 $bin bench env --config configs/swarm-16v8.toml --scaling --keep-density \
      --sizes 4v2,16v8,64v32,256v128,1024v512 --threads 1 | sed "s/^{/{\"repeat\":$r,/" >> "$out"
  done
  { python3 -c 'import json,sys; sys.path.insert(0,"scripts"); import speed_record; print(json.dumps(speed_record.machine()))'; cat "$out"; } > $data/swarm-bench.jsonl
  rm -f "$out"
fi

if [[ $step == baselines || $step == all ]]; then
  # The planner's step costs grow with n (its assignment is m x m x n): 20 episodes at 256v128.
  jobs=()
  for preset in $presets; do
    e=${episodes[$preset]}
    for policy in random scripted planner; do
      pe=$e
      [[ $policy == planner && $preset == swarm-256v128 ]] && pe=20
      jobs+=("{\"preset\":\"$preset\",\"policy\":\"$policy\",\"reallocation\":\"local\"}|$bin eval --config configs/$preset.toml --policy $policy --strategy mix --episodes $pe --seed $REPORT_SEED")
    done
    jobs+=("{\"preset\":\"$preset\",\"policy\":\"scripted\",\"reallocation\":\"exact\"}|$bin eval --config configs/$preset.toml --policy scripted --strategy mix --episodes $e --seed $REPORT_SEED --set allocation.reallocation=exact")
  done
  out=$(mktemp -d)
  touch $data/swarm-baselines.jsonl
  k=0
  for job in "${jobs[@]}"; do
    labels=${job%%|*} cmd=${job#*|}
    # A line already in the data file (same preset, policy and rule) is kept: the step resumes.
    kept=$(python3 -c 'import json,sys; want=json.loads(sys.argv[1]); [print(l.strip()) for l in open(sys.argv[2]) if all(json.loads(l).get(k)==v for k,v in want.items())]' "$labels" $data/swarm-baselines.jsonl | head -1)
    if [[ -n $kept ]]; then echo "$kept" > "$out/$k.json"; k=$((k + 1)); continue; fi
    # shellcheck disable=SC2086
    (timed_eval "$labels" taskset -c $((k % 2)) $cmd > "$out/$k.json") &
    k=$((k + 1))
    if (( k % 2 == 0 )); then wait; fi
  done
  wait
  cat "$out"/*.json | sort > $data/swarm-baselines.jsonl
  rm -rf "$out"
fi

# Trains run DIR of PRESET with seed SEED on core CORE (once), then flies it on each preset.
train_and_fly() {
  local dir=$1 preset=$2 seed=$3 core=$4 kind=$5
  shift 5
  if ! [ -f "$dir/train.json" ]; then
    rm -rf "$dir"
    taskset -c "$core" $bin train --config "configs/$preset.toml" --seed "$seed" --out "$dir" "$@" | tail -1 > "$dir.train.json"
    mv "$dir.train.json" "$dir/train.json"
  fi
  local wall
  wall=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["wall_s"])' "$dir/train.json")
  local fly=$presets
  [[ $kind == direct ]] && fly=$preset
  for target in $fly; do
    timed_eval "{\"kind\":\"$kind\",\"run\":\"$dir\",\"trained_on\":\"$preset\",\"seed\":$seed,\"preset\":\"$target\",\"train_wall_s\":$wall}" \
      taskset -c "$core" $bin eval --run "$dir" --config "configs/$target.toml" --strategy mix \
      --episodes "${episodes[$target]}" --seed "$REPORT_SEED"
  done
}

# Replaces the KIND lines of swarm-transfer.jsonl with DIR's fresh ones (the other kind's stay).
merge_kind() {
  local kind=$1 dir=$2
  touch $data/swarm-transfer.jsonl
  { grep -v "\"kind\": \"$kind\"" $data/swarm-transfer.jsonl || true; cat "$dir"/*.jsonl; } | sort > "$dir/all"
  mv "$dir/all" $data/swarm-transfer.jsonl
  rm -rf "$dir"
}

if [[ $step == transfer || $step == all ]]; then
  out=$(mktemp -d)
  for s in $(seq "$seeds"); do
    train_and_fly "runs/swarm/16v8-s$s" swarm-16v8 "$s" $(((s - 1) % 2)) transfer > "$out/$s.jsonl" &
    if (( s % 2 == 0 )); then wait; fi
  done
  wait
  merge_kind transfer "$out"
fi

if [[ $step == direct || $step == all ]]; then
  out=$(mktemp -d)
  for s in $(seq 2); do
    train_and_fly "runs/swarm/64v32-s$s" swarm-64v32 "$s" $((s - 1)) direct > "$out/$s.jsonl" &
  done
  wait
  merge_kind direct "$out"
fi
