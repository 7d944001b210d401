#!/usr/bin/env python3
"""The ablation table of docs/results.md from runs/ablation (experiments/run_jobs.py
runs/ablation/jobs.txt): per preset and variant, mean ± 95 % interval over seeds of the mix
capture and success rates on 500 fresh episodes, the difference to `all` (every change on),
and the fraction of the random-to-scripted gap closed.

    experiments/ablation_table.py RUNS_DIR BASELINES_JSONL
"""
import collections
import json
import os
import re
import sys

from stats import mean_ci

ORDER = ["all", "paper_obs", "no_realloc", "separate_nets", "global_critic", "paper_reward_rules",
         "no_danger_ramp", "no_td3", "one_step", "unscaled_reward", "none"]
WHAT = {
    "all": "every change on (the preset defaults)",
    "paper_obs": "Fig. 10's world-frame observation instead of the egocentric one",
    "no_realloc": "no re-allocation after a capture",
    "separate_nets": "one actor and critic per pursuer instead of shared",
    "global_critic": "critic sees all observations, not its own",
    "paper_reward_rules": "r_final to the captor only, r_bound for own exits only",
    "no_danger_ramp": "d_safe = d_danger = 5 m (collision penalty only): a candidate",
    "no_td3": "one critic, no target smoothing, no actor delay",
    "one_step": "1-step instead of 3-step returns",
    "unscaled_reward": "reward_scale 1 instead of 0.1",
    "none": "all of the above off at once (the learner before the learning work, last checkpoint)",
}



def main():
    root, baselines = sys.argv[1], sys.argv[2]
    base = {}
    for line in open(baselines):
        d = json.loads(line)
        base[(d["preset"], d["policy"], d["strategy"])] = d["capture_rate"]
    runs = collections.defaultdict(dict)
    for e in os.listdir(root):
        m = re.fullmatch(r"(paper-4v2(?:-inward)?)-(\w+)-s(\d+)", e)
        path = os.path.join(root, e, "eval.jsonl")
        if m and os.path.isfile(path):
            ev = {json.loads(l)["strategy"]: json.loads(l) for l in open(path)}
            runs[(m.group(1), m.group(2))][int(m.group(3))] = ev["mix"]
    print("| preset | variant | seeds | mix capture | mix success | capture - all (paired) | gap closed |")
    print("|---|---|---|---|---|---|---|")
    for preset in ("paper-4v2", "paper-4v2-inward"):
        rnd, scr = base[(preset, "random", "mix")], base[(preset, "scripted", "mix")]
        ref = runs.get((preset, "all"), {})
        for variant in ORDER:
            r = runs.get((preset, variant))
            if not r:
                continue
            cap = mean_ci([x["capture_rate"] for x in r.values()])
            suc = mean_ci([x["success_rate"] for x in r.values()])
            common = sorted(set(r) & set(ref))
            if variant != "all" and common:
                d = mean_ci([r[s]["capture_rate"] - ref[s]["capture_rate"] for s in common])
                diff = f"{d[0]:+.3f} ± {d[1]:.3f}"
            else:
                diff = "-"
            gap = (cap[0] - rnd) / (scr - rnd)
            print(f"| {preset} | {variant}: {WHAT[variant]} | {len(r)} | {cap[0]:.3f} ± {cap[1]:.3f} | "
                  f"{suc[0]:.3f} ± {suc[1]:.3f} | {diff} | {gap:.2f} |")


if __name__ == "__main__":
    main()
