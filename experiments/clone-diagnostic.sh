#!/usr/bin/env bash
# The behaviour-cloning diagnostic: the scripted interceptor cloned (DAgger,
# `pursuit clone`) into actors of 64-64 and 128-128 units from the egocentric and the paper's
# observation, three clone seeds each, evaluated beside the interceptor on 500 fresh
# episodes per strategy (the development seed of experiments/seeds.toml). One JSON line per clone into OUT (default
# runs/clone/diagnostic.jsonl), then a table.
#   experiments/clone-diagnostic.sh [OUT] [PRESET ...]
set -euo pipefail
cd "$(dirname "$0")/.."
PROVENANCE=- source experiments/seeds.sh # a choice: the development seed, no data file
out=${1:-runs/clone/diagnostic.jsonl}
shift || true
presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(paper-4v2 paper-2v2)
mkdir -p "$(dirname "$out")"
: > "$out.partial"
for preset in "${presets[@]}"; do
  for encoding in egocentric paper; do
    for hidden in "[64,64]" "[128,128]"; do
      for seed in 1 2 3; do
        "${CARGO_TARGET_DIR:-target}/release/pursuit" clone --config "configs/$preset.toml" --seed "$seed" \
          --set "observation.encoding=$encoding" --set "train.hidden=$hidden" |
          python3 -c "
import json, sys
rows = [json.loads(l) for l in sys.stdin]
last = [r for r in rows if r['kind'] == 'round'][-1]
ev = {(r['policy'], r['stats']['strategy']): r['stats'] for r in rows if r['kind'] == 'eval'}
print(json.dumps({'preset': '$preset', 'encoding': '$encoding', 'hidden': '$hidden', 'seed': $seed,
                  'fitted_mse': last['fitted_mse'], 'visited_mse': last['visited_mse'],
                  'clone': {s: ev[('clone', s)]['capture_rate'] for s in ['straight', 'curve', 'intelligent', 'mix']},
                  'scripted': {s: ev[('scripted', s)]['capture_rate'] for s in ['straight', 'curve', 'intelligent', 'mix']}}))
" >> "$out.partial"
      done
    done
  done
done
mv "$out.partial" "$out"
python3 - "$out" <<'PY'
import json, sys
sys.path.insert(0, "experiments")
from stats import mean_ci
rows = [json.loads(l) for l in open(sys.argv[1])]
groups = {}
for r in rows:
    groups.setdefault((r["preset"], r["encoding"], r["hidden"]), []).append(r)
print("| preset | observation | hidden | clone seeds | fitted / visited MSE | clone mix | clone straight / curve / intelligent | interceptor mix | interceptor straight / curve / intelligent |")
print("|---|---|---|---|---|---|---|---|---|")
for (preset, enc, hidden), rs in groups.items():
    f = lambda k: "%.3f ± %.3f" % mean_ci([r["clone"][k] for r in rs])
    single = " / ".join("%.3f" % (sum(r["clone"][k] for r in rs) / len(rs)) for k in ["straight", "curve", "intelligent"])
    sc = rs[0]["scripted"]
    print(f"| {preset} | {enc} | {hidden} | {len(rs)} | %.4f / %.4f | {f('mix')} | {single} | %.3f | %.3f / %.3f / %.3f |" % (
        sum(r["fitted_mse"] for r in rs) / len(rs), sum(r["visited_mse"] for r in rs) / len(rs),
        sc["mix"], sc["straight"], sc["curve"], sc["intelligent"]))
PY
