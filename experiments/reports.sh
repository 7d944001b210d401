#!/usr/bin/env bash
# Regenerates the committed reports from the runs of runs/main (experiments/run_jobs.py
# runs/main/jobs.txt): every run of a preset, evaluated on 100 episodes per strategy with
# evaluation the report seed (experiments/seeds.toml), plus the capture-rate figure the README shows.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-${CARGO_TARGET_DIR:-target}/release/pursuit}
source experiments/seeds.sh
for preset in paper-4v2 paper-4v2-inward paper-2v2; do
  runs=()
  for d in runs/main/"$preset"-m3ddpg-s* runs/main/"$preset"-pso-m3ddpg-s*; do
    [ -f "$d/eval.jsonl" ] && runs+=(--run "$d")
  done
  seeds=$(printf '%s\n' "${runs[@]}" | grep -o 's[0-9]*$' | sort -u | tr -d s | paste -sd, -)
  $bin report "${runs[@]}" --out "docs/results/$preset-report.html" --episodes 100 --seed "$REPORT_SEED" \
    --note "3000 rounds per run (preset defaults), seeds $seeds, 100 evaluation episodes per strategy (the report seed (experiments/seeds.toml)); built by experiments/reports.sh"
  cp "docs/results/$preset-report.figures/capture_rate_vs_rounds.png" "docs/results/$preset-capture-rate.png"
done
