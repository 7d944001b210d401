#!/usr/bin/env bash
# The paper's whole experiment per learner: `pursuit train` of M3DDPG and PSO-M3DDPG on
# paper-4v2, 3000 rounds, seed 1, one run at a time on all cores, timed by the run itself
# (its last line's wall_s); the times, with the machine, to docs/results/data/speed-runs.json.
# Run it with nothing else on the machine.
#   scripts/bench-runs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --quiet -p pursuit-cli
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for algo in m3ddpg pso-m3ddpg; do
  "$bin" train --config configs/paper-4v2.toml --algo "$algo" --seed 1 --out "$work/$algo" | tail -n 1 > "$work/$algo.json"
done
python3 - "$work" <<'PY'
import json, os, sys
sys.path.insert(0, "scripts")
import speed_record
summary = {algo: json.load(open(os.path.join(sys.argv[1], algo + ".json"))) for algo in ("m3ddpg", "pso-m3ddpg")}
for line in summary.values():
    line.pop("run")  # a temporary folder
print(json.dumps(summary, sort_keys=True))
speed_record.write("runs", summary)
PY
