#!/usr/bin/env bash
# The default learner's update built with `--features avx512` (gemm's AVX-512 kernels, off by
# default) against the default build, alternated REPEATS times (default 3) on one and two
# threads; the ranges, with the machine, to docs/results/data/speed-avx512.json. The avx512
# build goes to target/avx512 (its own target directory). Run it with nothing else on the
# machine, on a CPU with AVX-512.
#   scripts/bench-avx512.sh [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-3}
grep -q avx512f /proc/cpuinfo || { echo "this CPU has no AVX-512" >&2; exit 1; }
cargo build --release --locked --quiet -p pursuit-cli
CARGO_TARGET_DIR=target/avx512 cargo build --release --locked --quiet -p pursuit-cli --features avx512
default=${CARGO_TARGET_DIR:-target}/release/pursuit
avx512=target/avx512/release/pursuit
out=$(mktemp)
for _ in $(seq "$repeats"); do
  for t in 1 2; do
    for build in default avx512; do
      bin=$default
      [ "$build" = avx512 ] && bin=$avx512
      "$bin" bench train --config configs/paper-4v2.toml --updates 300 --threads "$t" --backend native |
        sed "s/^/{\"build\":\"$build\",\"threads\":$t,\"line\":/; s/$/}/" >> "$out"
    done
  done
done
python3 - "$out" "$repeats" <<'PY'
import collections, json, sys
sys.path.insert(0, "scripts")
import speed_record
ms = collections.defaultdict(list)
for l in open(sys.argv[1]):
    r = json.loads(l)
    ms[f'{r["build"]} {r["threads"]} thread(s) ms'].append(r["line"]["ms_per_update"])
summary = {k: [round(min(v), 3), round(max(v), 3)] for k, v in ms.items()}
summary["repeats"] = int(sys.argv[2])
print(json.dumps(summary, sort_keys=True))
speed_record.write("avx512", summary)
PY
rm -f "$out"
