#!/usr/bin/env bash
# The env against a numpy batched reference of the same game (crates/sim/bench/numpy_env.py),
# one thread each, 1024 envs of paper-4v2 under fixed random actions. First the reference
# replays trajectories of the Rust env (random and scripted pursuers, every preset and a
# variant with the other allocation rule and reward readings) and must agree with every
# step, so that the ratio compares the same work; then the two benches alternate REPEATS
# times (default 3) and the ranges and ratios are printed. numpy comes with the project's
# .venv (scripts/python-env.sh).
#   scripts/bench-numpy.sh [REPEATS]
#   scripts/bench-numpy.sh --check-only   # the replay checks alone, with $BIN (CI)
set -euo pipefail
cd "$(dirname "$0")/.."
check_only=false
[ "${1:-}" = --check-only ] && { check_only=true; shift; }
repeats=${1:-3}
[ -x .venv/bin/python ] || scripts/python-env.sh
if [ -z "${BIN:-}" ]; then cargo build --release --locked --quiet -p pursuit-cli; fi
bin=${BIN:-${CARGO_TARGET_DIR:-target}/release/pursuit}
ref=crates/sim/bench/numpy_env.py
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
.venv/bin/python $ref variant configs/paper-4v2-inward.toml > "$work/variant.toml"
for cfg in configs/paper-2v2.toml configs/paper-4v2.toml configs/paper-4v2-inward.toml "$work/variant.toml"; do
  for policy in random scripted; do
    $bin eval --config "$cfg" --policy "$policy" --episodes 50 --seed 4 --trajectories "$work/t.jsonl" > /dev/null
    echo "check $(basename "$cfg") $policy: $(.venv/bin/python $ref check "$cfg" "$work/t.jsonl")"
  done
done
$check_only && exit 0
out="$work/bench.jsonl"
for _ in $(seq "$repeats"); do
  $bin bench env --config configs/paper-4v2.toml --envs 1024 --steps 4000 --threads 1 >> "$out"
  .venv/bin/python $ref bench configs/paper-4v2.toml --envs 1024 --steps 300 >> "$out"
done
python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
rust = [r["env_steps_per_s"] for r in rows if "framework" not in r]
numpy = [r["env_steps_per_s"] for r in rows if "framework" in r]
for r in rows:
    print(json.dumps(r))
rng = lambda xs: [round(min(xs)), round(max(xs))]
ratio = [a / b for a, b in zip(rust, numpy)]
summary = {"rust_env_steps_per_s": rng(rust), "numpy_env_steps_per_s": rng(numpy),
           "rust_over_numpy": [round(min(ratio), 1), round(max(ratio), 1)]}
print(json.dumps(summary))
sys.path.insert(0, "scripts")
import speed_record
speed_record.write("numpy", {**summary, "repeats": len(rust)})
PY
