#!/usr/bin/env bash
# Every `pursuit bench` row of docs/results.md's speed table, REPEATS times (default 3),
# alternating the rows so that a noisy machine hits them alike, then the range of each row as
# JSON, after a line naming the machine: printed, and written to
# docs/results/data/speed.jsonl, which experiments/results_tables.py renders. Run it with
# nothing else on the machine. The PyTorch comparison is scripts/bench-torch.sh, the Python
# package's scripts/bench-python.sh.
#   scripts/bench-speed.sh [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
# docs/results/data/ only with PURSUIT_RECORD=1 (scripts/speed_record.py).
data_dir=$(python3 scripts/speed_record.py --dir)
repeats=${1:-3}
cargo build --release --locked --quiet -p pursuit-cli
bin=${CARGO_TARGET_DIR:-target}/release/pursuit
cfg=configs/paper-4v2.toml
out=$(mktemp)
for _ in $(seq "$repeats"); do
  for t in 1 2; do
    $bin bench env --config $cfg --envs 1024 --steps 8000 --threads $t | sed "s/^/{\"row\":\"env $t thread(s)\",\"line\":/; s/$/}/" >> "$out"
    $bin bench env --config $cfg --envs 1024 --steps 8000 --threads $t --stepper rayon | sed "s/^/{\"row\":\"env rayon $t thread(s)\",\"line\":/; s/$/}/" >> "$out"
  done
  $bin bench env --config $cfg --scaling --threads 1 | sed 's/^/{"row":"scaling","line":/; s/$/}/' >> "$out"
  for t in 1 2; do
    $bin bench train --config $cfg --updates 300 --threads $t --backend both | sed "s/^/{\"row\":\"update $t thread(s)\",\"line\":/; s/$/}/" >> "$out"
  done
  $bin bench train --config $cfg --updates 200 --threads 1 --all-shapes | sed 's/^/{"row":"update shapes","line":/; s/$/}/' >> "$out"
done
data="$data_dir/speed.jsonl"
python3 - "$out" "$repeats" > "$data.partial" <<'PY'
import collections, json, sys
sys.path.insert(0, "scripts")
import speed_record
print(json.dumps({**speed_record.machine(), "repeats": int(sys.argv[2])}))
ranges = collections.defaultdict(list)
for l in open(sys.argv[1]):
    r = json.loads(l)
    row, line = r["row"], r["line"]
    if "ms_per_update" in line:
        key = f'{row} {line["backend"]} shared={line["share_networks"]} critic={line["critic_input"]}'
        ranges[key + " ms"].append(line["ms_per_update"])
    elif "size" in line:
        ranges[f'{row} {line["size"]} agent-steps/s'].append(line["agent_steps_per_s"])
        ranges[f'{row} {line["size"]} per-agent cost vs 4v2'].append(line["per_agent_cost_vs_first"])
    else:
        ranges[f"{row} env-steps/s"].append(line["env_steps_per_s"])
for key, xs in ranges.items():
    print(json.dumps({"row": key, "min": round(min(xs), 4), "max": round(max(xs), 4), "runs": len(xs)}))
PY
mv "$data.partial" "$data"
cat "$data"
rm -f "$out"
