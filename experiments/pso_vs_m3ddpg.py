#!/usr/bin/env python3
"""PSO-M3DDPG against M3DDPG at equal rounds and at equal env steps.

    experiments/pso_vs_m3ddpg.py RUNS_DIR PRESET [PRESET ...]

Equal rounds: the final evaluation (eval.jsonl, mix, 500 fresh episodes) of RUNS_DIR/PRESET-ALGO-sS
after the preset's 3000 rounds. Equal env steps: for a budget N, the smallest final env-step
count among all runs of the preset, each run's best periodic evaluation (evals.jsonl, the
100 fixed episodes the run keeps checkpoint/best by) made within its first N env steps, which
is the policy a run with N env steps would have handed over. Means with 95 % intervals
(Student's t) over seeds, and the difference PSO - M3DDPG with its own interval.
"""
import json
import os
import re
import sys

from stats import mean_ci




def runs_of(root, preset, algo):
    out = {}
    for e in os.listdir(root):
        m = re.fullmatch(re.escape(f"{preset}-{algo}") + r"-s(\d+)", e)
        if m and os.path.isfile(os.path.join(root, e, "eval.jsonl")):
            out[int(m.group(1))] = os.path.join(root, e)
    return out


def main():
    root, presets = sys.argv[1], sys.argv[2:]
    print("| preset | comparison | M3DDPG capture | PSO-M3DDPG capture | PSO - M3DDPG | seeds |")
    print("|---|---|---|---|---|---|")
    for preset in presets:
        runs = {a: runs_of(root, preset, a) for a in ("m3ddpg", "pso-m3ddpg")}
        final = {}
        for a, rs in runs.items():
            final[a] = {}
            for s, d in rs.items():
                ev = {json.loads(l)["strategy"]: json.loads(l) for l in open(os.path.join(d, "eval.jsonl"))}
                final[a][s] = ev["mix"]["capture_rate"]
        budget = min(
            json.load(open(os.path.join(d, "checkpoint", "meta.json")))["env_steps"]
            for rs in runs.values()
            for d in rs.values()
        )
        at_budget = {}
        for a, rs in runs.items():
            at_budget[a] = {}
            for s, d in rs.items():
                rows = [json.loads(l) for l in open(os.path.join(d, "evals.jsonl"))]
                within = [r["capture_rate"] for r in rows if r["env_steps"] <= budget]
                at_budget[a][s] = max(within) if within else float("nan")
        for label, table in (("equal rounds (3000), final eval, 500 episodes", final),
                             (f"equal env steps ({budget}), periodic eval, 100 episodes", at_budget)):
            m = mean_ci(list(table["m3ddpg"].values()))
            p = mean_ci(list(table["pso-m3ddpg"].values()))
            common = sorted(set(table["m3ddpg"]) & set(table["pso-m3ddpg"]))
            d = mean_ci([table["pso-m3ddpg"][s] - table["m3ddpg"][s] for s in common]) if common else (float("nan"),) * 2
            print(f"| {preset} | {label} | {m[0]:.3f} ± {m[1]:.3f} | {p[0]:.3f} ± {p[1]:.3f} | {d[0]:+.3f} ± {d[1]:.3f} | {len(common)} |")


if __name__ == "__main__":
    main()
