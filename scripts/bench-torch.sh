#!/usr/bin/env bash
# The learner's update against the same update in PyTorch, side by side on one thread:
# `pursuit bench train --backend both` (native and candle) and crates/learn/bench/torch_update.py,
# alternated REPEATS times (default 5) so that a noisy machine hits all three alike.
# PyTorch goes into .venv-torch (created on first use, about 4 GB with its CUDA wheels).
#   scripts/bench-torch.sh [REPEATS] [PRESET]
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-5}
preset=${2:-configs/paper-4v2.toml}
if ! [ -x .venv-torch/bin/python ] || ! .venv-torch/bin/python -c "import torch" 2>/dev/null; then
  python3 -m venv .venv-torch
  .venv-torch/bin/pip install --quiet torch==2.15.0
fi
cargo build --release --locked --quiet -p pursuit-cli
pursuers=$(grep -A2 '^\[pursuers\]' "$preset" | sed -n 's/^count *= *\([0-9]*\).*/\1/p')
evaders=$(grep -A2 '^\[evaders\]' "$preset" | sed -n 's/^count *= *\([0-9]*\).*/\1/p')
batch=$(sed -n 's/^batch_size *= *\([0-9]*\).*/\1/p' "$preset")
out=$(mktemp)
for _ in $(seq "$repeats"); do
  "${CARGO_TARGET_DIR:-target}/release/pursuit" bench train --config "$preset" --updates 300 --threads 1 --backend both >> "$out"
  .venv-torch/bin/python crates/learn/bench/torch_update.py --pursuers "$pursuers" --evaders "$evaders" \
    --batch "$batch" --updates 300 >> "$out"
done
python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
series = {}
for r in rows:
    key = r.get("backend") or "pytorch"
    series.setdefault(key, []).append(r["ms_per_update"])
    print(json.dumps(r))
native, candle, torch = series["native"], series["candle"], series["pytorch"]
ratio = lambda a, b: [x / y for x, y in zip(a, b)]
rng = lambda xs: [round(min(xs), 3), round(max(xs), 3)]
summary = {
    "ms_native": rng(native), "ms_candle": rng(candle), "ms_pytorch": rng(torch),
    "pytorch_over_native": rng(ratio(torch, native)),
    "pytorch_over_candle": rng(ratio(torch, candle)),
    "candle_over_native": rng(ratio(candle, native)),
}
print(json.dumps(summary))
sys.path.insert(0, "scripts")
import speed_record
speed_record.write("torch", {**summary, "repeats": len(native)})
PY
rm -f "$out"
