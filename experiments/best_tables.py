#!/usr/bin/env python3
"""The tables of docs/training.md's "Past the interceptor" from runs/best.

    experiments/best_tables.py runs/best

Reads every runs/best/NAME-sSEED (eval.jsonl on seed 1000000, eval-fresh.jsonl on seed
2000000; experiments/train-eval.sh and best-eval.sh) and runs/best/baselines.jsonl (the
interceptor and the planner on both seeds' episodes). Prints, per preset and strategy, the
learner's mean and 95 % interval over seeds beside the interceptor and the planner, the
margin over the interceptor, the bar the issue set and whether it is met; then the unseen
scenarios' mix rows (met: the interval's lower end above the interceptor): runs named unseen-*
have best-jobs.sh's scaled budget, full-unseen-* best/paper-4v2's whole one; then the wall time
per run.
"""
import collections
import json
import os
import re
import sys

from stats import mean_ci

# The bars: interceptor + margin, by (preset, strategy).
MARGINS = {
    ("paper-4v2-inward", "mix"): 0.07,
    ("paper-4v2-inward", "straight"): 0.08,
    ("paper-4v2", "mix"): 0.025,
    ("paper-4v2", "straight"): 0.03,
    ("paper-2v2", "mix"): 0.024,
}


def main():
    root = sys.argv[1]
    base = {}
    for line in open(os.path.join(root, "baselines.jsonl")):
        d = json.loads(line)
        base[(d["preset"], d["policy"], d["seed"], d["strategy"])] = d["capture_rate"]
    groups = collections.defaultdict(list)
    for entry in sorted(os.listdir(root)):
        m = re.match(r"(.+)-s(\d+)$", entry)
        path = os.path.join(root, entry)
        if not m or not os.path.isfile(os.path.join(path, "eval.jsonl")):
            continue
        read = lambda f: {json.loads(l)["strategy"]: json.loads(l)["capture_rate"] for l in open(os.path.join(path, f))}
        fresh = read("eval-fresh.jsonl") if os.path.isfile(os.path.join(path, "eval-fresh.jsonl")) else {}
        meta = json.load(open(os.path.join(path, "checkpoint", "meta.json")))
        groups[m.group(1)].append({"seed": int(m.group(2)), 1000000: read("eval.jsonl"), 2000000: fresh, "wall": meta["wall_s"]})
    print("| preset | strategy | episodes' seed | learner (seeds) | interceptor | planner | margin | bar | met |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in ["paper-4v2", "paper-4v2-inward", "paper-2v2"]:
        runs = groups.get(name, [])
        if not runs:
            continue
        for strategy in ["mix", "straight", "curve", "intelligent"]:
            for seed in [1000000, 2000000]:
                values = [r[seed][strategy] for r in runs if strategy in r[seed]]
                if not values:
                    continue
                m, h = mean_ci(values)
                icp = base.get((name, "scripted", seed, strategy))
                pln = base.get((name, "planner", seed, strategy))
                margin = MARGINS.get((name, strategy))
                bar = "" if margin is None or icp is None else "%.3f" % (icp + margin)
                met = "" if not bar else ("yes" if m >= icp + margin else "no")
                print("| %s | %s | %d | %.3f ± %.3f (%d) | %s | %s | %s | %s | %s |" % (
                    name, strategy, seed, m, h, len(values),
                    "%.3f" % icp if icp is not None else "", "%.3f" % pln if pln is not None else "",
                    "%+.3f" % (m - icp) if icp is not None else "", bar, met))
    print()
    print("| unseen scenario | learner mix (seeds) | interval | interceptor | interval above the interceptor |")
    print("|---|---|---|---|---|")
    for name, runs in sorted(groups.items(), key=lambda g: (g[0].replace("full-", ""), g[0])):
        scenario = name.replace("full-", "", 1)
        if not scenario.startswith("unseen-"):
            continue
        values = [r[1000000]["mix"] for r in runs]
        m, h = mean_ci(values)
        icp = base.get((scenario, "scripted", 1000000, "mix"))
        label = scenario[len("unseen-"):] + (", best/paper-4v2's whole budget" if name != scenario else ", scaled budget")
        print("| %s | %.3f (%d) | [%.3f, %.3f] | %.3f | %s |" % (
            label, m, len(values), m - h, m + h, icp, "yes" if m - h > icp else "no"))
    print()
    print("| runs | wall s per run (min-max) |")
    print("|---|---|")
    for name, runs in sorted(groups.items()):
        walls = [r["wall"] for r in runs]
        print("| %s | %.0f-%.0f |" % (name, min(walls), max(walls)))


if __name__ == "__main__":
    main()
