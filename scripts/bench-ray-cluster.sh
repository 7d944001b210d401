#!/usr/bin/env bash
# The RLlib example's throughput on a Ray cluster of this machine: one node with one
# EnvRunner, then two nodes (a head on 127.0.0.1 and a second joining it) with one EnvRunner
# each, ITERATIONS iterations of 2000 env steps each (default 4; the first, which starts the
# runners, is left out of the median). Writes docs/results/data/ray-cluster.jsonl after a
# line naming the machine; docs/python.md renders it. Run it with nothing else running.
#   scripts/bench-ray-cluster.sh [ITERATIONS]
set -euo pipefail
cd "$(dirname "$0")/.."
# docs/results/data/ only with PURSUIT_RECORD=1 (scripts/speed_record.py).
data_dir=$(python3 scripts/speed_record.py --dir)
iterations=${1:-4}
scripts/python-env.sh
py=.venv/bin/python ray=.venv/bin/ray
export RAY_USAGE_STATS_ENABLED=0
# Token authentication (Ray 2.61's default; older Rays ignore it): one token for this cluster,
# for both nodes and the driver, so that no ~/.ray/ token is needed or made.
export RAY_AUTH_MODE=token
RAY_AUTH_TOKEN=$($py -c 'import secrets; print(secrets.token_hex(32))')
export RAY_AUTH_TOKEN
port=$($py -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
temp=$(mktemp -d /tmp/rayXXXX)
out=$(mktemp)
trap '$ray stop --force >/dev/null 2>&1 || true; rm -rf "$temp" "$out"' EXIT
run() {
  local nodes=$1
  $py crates/py/examples/rllib_ppo.py --config configs/paper-4v2.toml --address "127.0.0.1:$port" \
    --workers "$nodes" --envs-per-worker 4 --iterations "$iterations" --batch 2000 --eval-episodes 5 |
    $py -c 'import json,sys,statistics
nodes=int(sys.argv[1]); lines=[json.loads(l) for l in sys.stdin if l.startswith("{")]
its=[l for l in lines if "iteration" in l][1:]
runners=next(l["env_runners"] for l in lines if "env_runners" in l)
print(json.dumps({"nodes": nodes, "env_runners": len(runners), "runner_nodes": len({r["node"] for r in runners}),
  "iterations": len(its), "env_steps_per_s": statistics.median(l["env_steps_per_s"] for l in its),
  "sample_seconds": statistics.median(l["sample_seconds"] for l in its), "learn_seconds": statistics.median(l["learn_seconds"] for l in its)}))' "$nodes" >> "$out"
}
$ray start --head --node-ip-address=127.0.0.1 --port="$port" --num-cpus=1 --include-dashboard=false --disable-usage-stats --temp-dir="$temp" >/dev/null
run 1
$ray start --address="127.0.0.1:$port" --node-ip-address=127.0.0.1 --num-cpus=1 --disable-usage-stats >/dev/null
run 2
{ python3 -c 'import json,sys; sys.path.insert(0,"scripts"); import speed_record; print(json.dumps(speed_record.machine()))'; cat "$out"; } > "$data_dir/ray-cluster.jsonl"
cat "$data_dir/ray-cluster.jsonl"
