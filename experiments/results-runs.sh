#!/usr/bin/env bash
# Makes the raw results that the committed tables are rendered from (docs/results/data/,
# rendered by experiments/results_tables.py): on the presets paper-4v2, paper-2v2 and
# paper-4v2-inward, every evaluation on 500 fresh episodes per evader strategy of the report
# seed (experiments/seeds.toml: no choice reads those episodes), each line with its episodes'
# captures (the tables' intervals resample them) and the binary's provenance (commit, clean
# tree, build, machine; a binary built from uncommitted code is refused).
#   experiments/results-runs.sh all         # every step below, in order, from scratch
#   experiments/results-runs.sh baselines   # random, interceptors, planner, search: baselines.jsonl
#   experiments/results-runs.sh bounds      # pursuit bound, straight and curve: bounds.jsonl
#   experiments/results-runs.sh allocation  # the interceptor under both allocation rules: allocation.jsonl
#   experiments/results-runs.sh main        # M3DDPG, PSO-M3DDPG, 3000 rounds, 5 (10) seeds: runs/main.jsonl
#   experiments/results-runs.sh best        # configs/best (MAPPO from the planner's clone): runs/best.jsonl
#   experiments/results-runs.sh clone       # the planner's DAgger clone beside the planner: clone.jsonl
#   experiments/results-runs.sh ceiling     # issue 30's learner methods (ceiling-jobs.sh): runs/ceiling.jsonl
#   experiments/results-runs.sh ablation    # M3DDPG, 1000 rounds, one default off at a time: runs/ablation.jsonl
#   experiments/results-runs.sh unseen      # M3DDPG on configs/unseen: runs/unseen.jsonl (and unseen-baselines)
#   experiments/results-runs.sh unseen-baselines # the baselines on configs/unseen: unseen-baselines.jsonl
#   experiments/results-runs.sh best-unseen # configs/best's learner on configs/unseen: runs/best-unseen.jsonl
#   experiments/results-runs.sh clone-unseen # the planner's clone on configs/unseen: clone-unseen.jsonl
#   experiments/results-runs.sh duel        # the two-sided game and the league: robustness.json
#   experiments/results-runs.sh figures     # docs/results/time-to-skill-PRESET.png from main's and best's runs
# Run folders go under runs/ (git ignores it); finished runs are skipped, so a stopped
# command continues where it stopped. DATA=DIR writes the data files there instead of
# docs/results/data (a look at new numbers before they replace the committed ones).
# Times on this 2-core machine (one run per core): baselines about 25 minutes (the search is
# most of it), bounds a few minutes, allocation two, main about 35, best about 45, clone 10, ceiling about 60,
# ablation about 40, unseen with its baselines about 50, best-unseen about 30, clone-unseen 5,
# duel about 2 hours: `all` about 6 hours.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
source experiments/seeds.sh
data=${DATA:-docs/results/data}
presets=(paper-4v2 paper-2v2 paper-4v2-inward)
mkdir -p "$data/runs" runs
tagged() { # KEY=VALUE ...: adds the keys, and the binary's provenance, to every JSON line of stdin
  python3 -c 'import json, os, sys
extra = dict(kv.split("=", 1) for kv in sys.argv[1:])
for k, v in extra.items():
    extra[k] = int(v) if v.isdigit() else v
extra["provenance"] = json.loads(os.environ["PROVENANCE"])
for line in sys.stdin:
    d = json.loads(line); d.update(extra); print(json.dumps(d, sort_keys=True))' "$@"
}
baseline() { # CONFIG NAME CACHE POLICY SEED EPISODES STRATEGY: one evaluation, tagged, cached
  # in runs/baselines/CACHE-POLICY-SEED-EPISODES-STRATEGY.jsonl (a finished one is not made again)
  local f=runs/baselines/$3-$4-$5-$6-$7.jsonl
  mkdir -p runs/baselines
  [ -f "$f" ] || { "$bin" eval --config "$1" --policy "$4" --episodes "$6" --strategy "$7" --seed "$5" --per-episode |
    tagged preset="$2" policy="$4" seed="$5" > "$f.partial" && mv "$f.partial" "$f"; }
  cat "$f"
}
case ${1:-} in
  baselines)
    # Each evaluation goes to its own file under runs/baselines/ (a finished one is not made
    # again), then all of them, in this order, into the data file.
    one() { baseline "configs/$1.toml" "$1" "$1" "${@:2}"; } # PRESET POLICY SEED EPISODES STRATEGY
    for preset in "${presets[@]}"; do
      for policy in random scripted scripted-exit-aware planner belief-planner search search-oracle; do
        one "$preset" "$policy" "$REPORT_SEED" "$REPORT_EPISODES" all
      done
      # The interceptor and the planner on the periodic evaluations' own episodes
      # (run/evaluation.rs's PERIODIC_EVAL_SEED; 100 episodes for M3DDPG's presets, 500 for
      # configs/best), the levels experiments/results_tables.py's time-to-skill table
      # measures against.
      for episodes in 100 500; do
        for policy in scripted planner; do
          one "$preset" "$policy" 6840378087721402369 "$episodes" mix
        done
      done
    done > "$data/baselines.jsonl.partial"
    mv "$data/baselines.jsonl.partial" "$data/baselines.jsonl"
    ;;
  bounds)
    for preset in "${presets[@]}"; do
      for strategy in straight curve; do
        "$bin" bound --config "configs/$preset.toml" --strategy "$strategy" --episodes "$REPORT_EPISODES" \
          --seed "$REPORT_SEED" | tagged preset="$preset" strategy="$strategy" seed="$REPORT_SEED"
      done
      # A larger sample of other episodes on the Table 1 presets, beside the outside
      # estimate of issue 30 (600 episodes of its own).
      if [[ $preset != *inward ]]; then
        "$bin" bound --config "configs/$preset.toml" --strategy straight --episodes 5000 --seed 7 |
          tagged preset="$preset" strategy=straight seed=7
      fi
    done > "$data/bounds.jsonl.partial"
    for config in configs/unseen/*.toml; do
      for strategy in straight curve; do
        "$bin" bound --config "$config" --strategy "$strategy" --episodes "$REPORT_EPISODES" --seed "$REPORT_SEED" |
          tagged preset="$(basename "$config" .toml)" strategy="$strategy" seed="$REPORT_SEED"
      done
    done >> "$data/bounds.jsonl.partial"
    mv "$data/bounds.jsonl.partial" "$data/bounds.jsonl"
    ;;
  allocation)
    # docs/defaults.md's allocation table: the scripted interceptor under eq. 4 as printed and
    # under the rotation-invariant rule (the default), on every paper preset, mix.
    for preset in paper-2v2 paper-4v2 paper-2v2-inward paper-4v2-inward; do
      for rule in paper-eq4 rotation-invariant; do
        "$bin" eval --config "configs/$preset.toml" --policy scripted --strategy mix --episodes "$REPORT_EPISODES" \
          --seed "$REPORT_SEED" --per-episode --set "allocation.rule=$rule" |
          tagged preset="$preset" policy=scripted rule="$rule" seed="$REPORT_SEED"
      done
    done > "$data/allocation.jsonl.partial"
    mv "$data/allocation.jsonl.partial" "$data/allocation.jsonl"
    ;;
  main)
    mkdir -p runs/main
    for s in 1 2 3 4 5; do
      for p in paper-4v2 paper-4v2-inward; do
        echo "runs/main/$p-m3ddpg-s$s $p m3ddpg $s"
        echo "runs/main/$p-pso-m3ddpg-s$s $p pso-m3ddpg $s"
      done
      echo "runs/main/paper-2v2-m3ddpg-s$s paper-2v2 m3ddpg $s"
    done > runs/main/presets.txt
    # Seeds 6-10 of M3DDPG on the Table 1 presets: is it level with the interceptor?
    for s in 6 7 8 9 10; do
      for p in paper-4v2 paper-2v2; do echo "runs/main/$p-m3ddpg-s$s $p m3ddpg $s"; done
    done >> runs/main/presets.txt
    experiments/run_jobs.py runs/main/presets.txt
    experiments/collect_runs.py runs/main/presets.txt > "$data/runs/main.jsonl.partial"
    mv "$data/runs/main.jsonl.partial" "$data/runs/main.jsonl"
    ;;
  best)
    mkdir -p runs/best
    for preset in "${presets[@]}"; do
      for s in 1 2 3 4 5; do echo "runs/best/$preset-s$s best/$preset mappo $s"; done
    done > runs/best/presets.txt
    experiments/run_jobs.py runs/best/presets.txt
    experiments/collect_runs.py runs/best/presets.txt > "$data/runs/best.jsonl.partial"
    mv "$data/runs/best.jsonl.partial" "$data/runs/best.jsonl"
    ;;
  ceiling)
    # Every learner method tried to end above the planner, one training seed per preset
    # (experiments/ceiling-jobs.sh); the MAPPO runs also evaluated at their last checkpoint.
    mkdir -p runs/ceiling
    experiments/ceiling-jobs.sh 1 > runs/ceiling/jobs.txt
    experiments/run_jobs.py runs/ceiling/jobs.txt
    for run in runs/ceiling/*-mappo-s*; do
      [[ -d $run && ! -f $run/eval-last.jsonl ]] || continue
      "$bin" eval --run "$run" --checkpoint last --episodes "$REPORT_EPISODES" --strategy all \
        --seed "$REPORT_SEED" --per-episode --out "$run/eval-last.jsonl" >/dev/null &
      while [ "$(jobs -r | wc -l)" -ge 2 ]; do sleep 1; done
    done
    wait
    experiments/collect_runs.py runs/ceiling/jobs.txt > "$data/runs/ceiling.jsonl.partial"
    mv "$data/runs/ceiling.jsonl.partial" "$data/runs/ceiling.jsonl"
    ;;
  clone)
    # The planner's DAgger clone beside its teacher (pursuit clone's defaults), seeds 1-3:
    # one line per run, policy and strategy; two runs at a time, each into its own file.
    mkdir -p runs/clone
    for preset in "${presets[@]}"; do
      for s in 1 2 3; do
        one=runs/clone/$preset-s$s.jsonl
        [ -f "$one" ] && continue
        ( "$bin" clone --config "configs/$preset.toml" --teacher planner --seed "$s" \
            --eval-episodes "$REPORT_EPISODES" --eval-seed "$REPORT_SEED" | grep '"kind":"eval"' | tagged preset="$preset" seed="$s" > "$one.partial" &&
          mv "$one.partial" "$one" ) &
        while [ "$(jobs -r | wc -l)" -ge 2 ]; do sleep 1; done
      done
    done
    wait
    for preset in "${presets[@]}"; do cat runs/clone/"$preset"-s{1,2,3}.jsonl; done > "$data/clone.jsonl.partial"
    mv "$data/clone.jsonl.partial" "$data/clone.jsonl"
    ;;
  ablation)
    # M3DDPG at 1000 rounds, seeds 1-3, each default switched off on its own and all at once
    # (the job lines experiments/experiment-jobs.sh writes).
    experiments/experiment-jobs.sh > /dev/null
    experiments/run_jobs.py runs/ablation/jobs.txt
    experiments/collect_runs.py runs/ablation/jobs.txt > "$data/runs/ablation.jsonl.partial"
    mv "$data/runs/ablation.jsonl.partial" "$data/runs/ablation.jsonl"
    ;;
  unseen)
    # The preset defaults on the scenarios no preset contains (configs/unseen/*.toml): M3DDPG,
    # seeds 1-5 on g1-g3, seeds 1-3 on g4 (also with observation.evader_slots = 2), and the
    # baselines on the same episodes (unseen-baselines.jsonl; the planner's unseen numbers
    # come from other episodes, docs/results.md).
    mkdir -p runs/unseen
    {
      for s in 1 2 3 4 5; do
        for g in g1-6v3 g2-3v1 g3-6v2; do echo "runs/unseen/$g-m3ddpg-s$s unseen/$g m3ddpg $s"; done
      done
      for s in 1 2 3; do
        echo "runs/unseen/g4-8v4-m3ddpg-s$s unseen/g4-8v4 m3ddpg $s"
        echo "runs/unseen/g4-8v4-slots2-m3ddpg-s$s unseen/g4-8v4 m3ddpg $s --set observation.evader_slots=2"
      done
    } > runs/unseen/jobs.txt
    "$0" unseen-baselines
    experiments/run_jobs.py runs/unseen/jobs.txt
    experiments/collect_runs.py runs/unseen/jobs.txt > "$data/runs/unseen.jsonl.partial"
    mv "$data/runs/unseen.jsonl.partial" "$data/runs/unseen.jsonl"
    ;;
  unseen-baselines)
    # Every baseline but the search's oracle reference on the unseen scenarios, 500 episodes
    # per strategy of the report seed (the search costs minutes per scenario there), each
    # evaluation in its own file under runs/baselines/ (a finished one is not made again).
    for config in configs/unseen/*.toml; do
      name=$(basename "$config" .toml)
      for policy in random scripted scripted-exit-aware planner belief-planner search; do
        baseline "$config" "$name" "unseen-$name" "$policy" "$REPORT_SEED" "$REPORT_EPISODES" all
      done
    done > "$data/unseen-baselines.jsonl.partial"
    mv "$data/unseen-baselines.jsonl.partial" "$data/unseen-baselines.jsonl"
    ;;
  best-unseen)
    # configs/best/paper-4v2's learner carried over to configs/unseen (experiments/best-jobs.sh
    # merges the sections and scales the budget down), three seeds each.
    experiments/best-jobs.sh > /dev/null
    grep ' \.\./runs/best/configs/unseen-' runs/best/jobs.txt > runs/best/unseen.txt
    experiments/run_jobs.py runs/best/unseen.txt
    experiments/collect_runs.py runs/best/unseen.txt > "$data/runs/best-unseen.jsonl.partial"
    mv "$data/runs/best-unseen.jsonl.partial" "$data/runs/best-unseen.jsonl"
    ;;
  clone-unseen)
    # The planner's clone (seed 1) and its teacher on each unseen scenario, 300 episodes of
    # the report seed per strategy.
    mkdir -p runs/clone
    for config in configs/unseen/*.toml; do
      name=$(basename "$config" .toml)
      one=runs/clone/unseen-$name-s1.jsonl
      [ -f "$one" ] && continue
      ( "$bin" clone --config "$config" --teacher planner --seed 1 --eval-episodes 300 --eval-seed "$REPORT_SEED" |
          grep '"kind":"eval"' | tagged preset="$name" seed=1 > "$one.partial" && mv "$one.partial" "$one" ) &
      while [ "$(jobs -r | wc -l)" -ge 2 ]; do sleep 1; done
    done
    wait
    cat runs/clone/unseen-*-s1.jsonl > "$data/clone-unseen.jsonl.partial"
    mv "$data/clone-unseen.jsonl.partial" "$data/clone-unseen.jsonl"
    ;;
  duel)
    # configs/duel-4v2.toml (both teams learn), issue 32: MADDPG and M3DDPG seeds 1-10 and
    # M3DDPG leagues seeds 1-5 at 1000 rounds each, every run's and league's worst case under
    # the plateau rule, the cross-play matrix, into robustness.json. About 1.5 hours on two cores.
    for step in train league exploit crossplay timing data; do
      experiments/robustness.sh "$step"
    done
    # The larger budget: M3DDPG at 3000 rounds against leagues of 1000 + 2 x 2 x 500 rounds,
    # exploiters capped at 1000 rounds, into robustness-3000.json (about 35 minutes more).
    for step in train league exploit data; do
      OUT=runs/robust3000 SEEDS=5 ALGOS=m3ddpg LEAGUE_INIT=1000 LEAGUE_EPISODES=500 CAP=1000 \
        DATA=robustness-3000.json experiments/robustness.sh "$step" 3000
    done
    ;;
  figures)
    # The periodic evaluations of configs/best's and M3DDPG's runs (seeds 1-5) against wall
    # time, with the interceptor's and the planner's levels on the same periodic episodes
    # (baselines.jsonl) drawn across: the time-to-skill table's curves.
    for preset in "${presets[@]}"; do
      refs=$(python3 -c 'import json, sys
for l in open(sys.argv[1]):
    d = json.loads(l)
    if d["preset"] == sys.argv[2] and d["seed"] == 6840378087721402369:
        name = {"scripted": "interceptor"}.get(d["policy"], d["policy"])
        print("--reference %s-%d=%s" % (name, d["episodes"], d["capture_rate"]))' "$data/baselines.jsonl" "$preset")
      runs=()
      for s in 1 2 3 4 5; do runs+=(--run "runs/best/$preset-s$s" --run "runs/main/$preset-m3ddpg-s$s"); done
      # shellcheck disable=SC2086 # the references are separate words
      "$bin" plot "${runs[@]}" $refs --out "runs/figures/$preset" > /dev/null
      cp "runs/figures/$preset/eval_capture_rate_vs_wall_s.png" "docs/results/time-to-skill-$preset.png"
    done
    ;;
  all)
    # Everything from scratch on the report seed: the run folders of earlier commits are moved
    # aside (runs/before-all-DATE), then every step in order.
    if [ -d runs ] && [ -n "$(ls -A runs 2>/dev/null)" ]; then
      mv runs "runs-before-all-$(date +%Y%m%d-%H%M%S)"
      mkdir -p runs
    fi
    for step in baselines bounds allocation main best clone ceiling ablation unseen best-unseen clone-unseen duel figures; do
      echo "== $step ($(date +%H:%M:%S))" >&2
      "$0" "$step"
    done
    ;;
  *)
    echo "usage: $0 all|baselines|bounds|main|best|clone|ablation|unseen|unseen-baselines|best-unseen|clone-unseen|duel|figures" >&2
    exit 2
    ;;
esac
