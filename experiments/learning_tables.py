#!/usr/bin/env python3
"""Aggregates evaluated runs into markdown tables.

    experiments/learning_tables.py RUNS_DIR BASELINES_JSONL [--strategies mix,straight,...]

Runs are folders RUNS_DIR/NAME-sSEED holding eval.jsonl (experiments/train-eval.sh); they are
grouped by NAME. Each row: the number of seeds, mean and 95 % interval (Student's t) of the
capture and success rates, the mean training wall time, and the fraction of the gap between
the random and the scripted baseline that the mean capture rate closes. NAME's preset is
the longest preset name NAME starts with; pass --preset-of NAME=PRESET otherwise.
"""
import argparse
import collections
import json
import os
import re

from stats import mean_ci




def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("baselines")
    ap.add_argument("--strategies", default="mix")
    ap.add_argument("--preset-of", action="append", default=[])
    args = ap.parse_args()
    preset_of = dict(p.split("=", 1) for p in args.preset_of)
    base = {}
    for line in open(args.baselines):
        d = json.loads(line)
        base[(d["preset"], d["policy"], d["strategy"])] = d
    groups = collections.defaultdict(list)
    for entry in sorted(os.listdir(args.runs)):
        m = re.match(r"(.+)-s(\d+)$", entry)
        path = os.path.join(args.runs, entry)
        if not m or not os.path.isfile(os.path.join(path, "eval.jsonl")):
            continue
        evals = {json.loads(l)["strategy"]: json.loads(l) for l in open(os.path.join(path, "eval.jsonl"))}
        meta = json.load(open(os.path.join(path, "checkpoint", "meta.json")))
        groups[m.group(1)].append((int(m.group(2)), evals, meta))
    strategies = args.strategies.split(",")
    print("| run | strategy | seeds | capture mean ± 95 % | success mean ± 95 % | random / scripted capture | gap closed | wall s |")
    print("|---|---|---|---|---|---|---|---|")
    for name, runs in groups.items():
        matching = [p for (p, _, _) in base if name.startswith(p + "-")]
        preset = preset_of.get(name) or max(matching, key=len, default=None)
        for s in strategies:
            cap = [r[1][s]["capture_rate"] for r in runs]
            suc = [r[1][s]["success_rate"] for r in runs]
            wall = sum(r[2]["wall_s"] for r in runs) / len(runs)
            cm, ch = mean_ci(cap)
            sm, sh = mean_ci(suc)
            rnd = base.get((preset, "random", s))
            scr = base.get((preset, "scripted", s))
            if rnd and scr:
                gap = (cm - rnd["capture_rate"]) / (scr["capture_rate"] - rnd["capture_rate"])
                bl = "%.3f / %.3f" % (rnd["capture_rate"], scr["capture_rate"])
                gap = "%.2f" % gap
            else:
                bl, gap = "-", "-"
            print(f"| {name} | {s} | {len(runs)} | {cm:.3f} ± {ch:.3f} | {sm:.3f} ± {sh:.3f} | {bl} | {gap} | {wall:.0f} |")


if __name__ == "__main__":
    main()
