#!/usr/bin/env bash
# Fingerprints of what the toolkit computes, for checking that a refactor changes no
# behaviour: scripted rollouts (trajectory bytes), short MADDPG, M3DDPG, PSO-M3DDPG, MAPPO and
# two-sided runs and an exploit run (episode and evaluation rows without their wall times,
# checkpoint tensors), and evaluations. Run it with two builds and diff the outputs:
#   scripts/behaviour-check.sh path/to/old/pursuit /tmp/old.txt
#   scripts/behaviour-check.sh target/release/pursuit /tmp/new.txt
#   diff /tmp/old.txt /tmp/new.txt
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$1
out=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
strip_wall() { python3 -c '
import json, sys
for line in open(sys.argv[1]):
    row = json.loads(line)
    row.pop("wall_s", None)
    print(json.dumps(row, sort_keys=True))' "$1"; }
{
  for policy in scripted planner random; do
    "$bin" rollout --config configs/paper-4v2.toml --policy "$policy" --episodes 4 --out "$work/$policy.jsonl" >/dev/null
    echo "rollout $policy $(sha256sum < "$work/$policy.jsonl")"
  done
  "$bin" rollout --config configs/paper-2v2.toml --policy scripted-exit-aware --episodes 4 --out "$work/exit.jsonl" >/dev/null && echo "rollout exit-aware $(sha256sum < "$work/exit.jsonl")"
  # The swarm rules' trajectories (pursuers that leave the field), and the search's choices.
  "$bin" rollout --config configs/swarm-16v8.toml --policy scripted --episodes 3 --seed 5 --out "$work/swarm.jsonl" >/dev/null && echo "rollout swarm-16v8 $(sha256sum < "$work/swarm.jsonl")"
  for policy in search belief-planner; do
    echo "eval $policy $("$bin" eval --config configs/paper-4v2.toml --policy "$policy" --strategy mix --episodes 6 2>/dev/null | sha256sum)"
  done
  train() { # name, extra args
    local name=$1; shift
    "$bin" train --seed 3 --out "$work/$name" "$@" >/dev/null 2>&1
    echo "run $name episodes $(strip_wall "$work/$name/episodes.jsonl" | sha256sum)"
    echo "run $name evals $(strip_wall "$work/$name/evals.jsonl" | sha256sum)"
    for f in generations.jsonl updates.jsonl; do
      [[ -f $work/$name/$f ]] && echo "run $name $f $(strip_wall "$work/$name/$f" | sha256sum)"
    done
    echo "run $name tensors $(sha256sum < "$work/$name/checkpoint/networks.safetensors")"
    [[ -f $work/$name/checkpoint/best/networks.safetensors ]] && echo "run $name best $(sha256sum < "$work/$name/checkpoint/best/networks.safetensors")"
    true
  }
  small=(--set train.eval_every=40 --set train.eval_episodes=20 --set train.checkpoint_every=50)
  train maddpg --config configs/paper-4v2.toml --algo maddpg --episodes 120 "${small[@]}" --set train.warmup_steps=2000
  train m3ddpg --config configs/paper-4v2.toml --algo m3ddpg --episodes 120 "${small[@]}" --set train.warmup_steps=2000
  train pso --config configs/paper-4v2.toml --algo pso-m3ddpg --episodes 150 "${small[@]}" --set train.warmup_steps=2000
  train mappo --config configs/paper-4v2.toml --algo mappo --episodes 600 "${small[@]}"
  train duel --config configs/duel-4v2.toml --algo m3ddpg --episodes 120 "${small[@]}" --set train.warmup_steps=2000
  "$bin" exploit --run "$work/duel" --side evaders --episodes 60 --seed 5 --out "$work/exploit" >/dev/null 2>&1
  echo "exploit episodes $(strip_wall "$work/exploit/episodes.jsonl" | sha256sum)"
  echo "exploit line $(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); [d.pop(k) for k in ("run","out")]; print(json.dumps(d, sort_keys=True))' "$work/exploit/exploit.json" | sha256sum)"
  echo "exploit tensors $(sha256sum < "$work/exploit/checkpoint/networks.safetensors")"
  # A resumed run: killed by an episode cap, then continued.
  "$bin" train --config configs/paper-4v2.toml --algo m3ddpg --seed 4 --out "$work/resumed" --episodes 60 "${small[@]}" --set train.warmup_steps=2000 >/dev/null 2>&1
  "$bin" train --resume "$work/resumed" --episodes 120 >/dev/null 2>&1
  echo "resumed episodes $(strip_wall "$work/resumed/episodes.jsonl" | sha256sum)"
  for run in m3ddpg mappo; do
    "$bin" eval --run "$work/$run" --strategy mix --episodes 50 --out "$work/$run-eval.jsonl" >/dev/null 2>&1
    echo "eval $run $(strip_wall "$work/$run-eval.jsonl" | sha256sum)"
  done
  echo "eval duel $("$bin" eval --pursuers "$work/duel" --evaders "$work/duel" --episodes 50 2>/dev/null | sed 's#"[^"]*/duel"#RUN#g' | sha256sum)"
} > "$out"
cat "$out"
