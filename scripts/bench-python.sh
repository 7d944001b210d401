#!/usr/bin/env bash
# The Python package's speed, side by side in one process: parallel_env against mpe2's
# simple_tag_v3 (4 adversaries, 2 good agents) and vector_env with 1024 envs on one thread.
# Prints one line per repeat, then the ranges as JSON, also written to
# docs/results/data/speed-python.json with the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/python-env.sh bench
out=$(mktemp)
.venv/bin/python crates/py/bench/bench_envs.py "$@" | tee "$out"
# The last line (the ranges), with the machine, for docs/results.md's speed comparisons.
python3 - "$out" <<'PY'
import datetime, json, os, sys
summary = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
summary.update(machine=cpu, cores=os.cpu_count(), date=datetime.date.today().isoformat())
with open("docs/results/data/speed-python.json.partial", "w") as f:
    f.write(json.dumps(summary, sort_keys=True) + "\n")
os.replace("docs/results/data/speed-python.json.partial", "docs/results/data/speed-python.json")
PY
rm -f "$out"
