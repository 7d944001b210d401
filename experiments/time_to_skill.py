#!/usr/bin/env python3
"""Wall time and env steps each run takes to reach the interceptor's capture rate.

    experiments/time_to_skill.py RUN [RUN ...]

For each run folder: the interceptor's capture rate on the run's own periodic-evaluation
episodes (the same `train.eval_episodes` episodes from the same seed, strategy of the preset;
`pursuit eval --policy scripted`), and the first periodic evaluation (evals.jsonl) whose
capture rate reaches it: its wall seconds (a clone's included; the clone's own seconds are the
first episode's) and env steps, and the share of the later evaluations that stay at or above
it. Runs are grouped by algorithm and preset (the folder name without -sSEED); prints a
markdown table of the ranges.
"""
import collections
import json
import os
import re
import subprocess
import sys

PERIODIC_EVAL_SEED = 0x5EED_E7A1_0000_0001
BIN = os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "pursuit")


def interceptor_rate(run, episodes, cache={}):
    config = os.path.join(run, "config.toml")
    key = (open(config).read().split("[reward]")[0], episodes)
    if key not in cache:
        out = subprocess.run(
            [BIN, "eval", "--config", config, "--policy", "scripted", "--episodes", str(episodes),
             "--seed", str(PERIODIC_EVAL_SEED)], check=True, capture_output=True, text=True).stdout
        cache[key] = json.loads(out.strip().splitlines()[-1])["capture_rate"]
    return cache[key]


def main():
    groups = collections.defaultdict(list)
    for run in sys.argv[1:]:
        evals = [json.loads(l) for l in open(os.path.join(run, "evals.jsonl"))]
        meta = json.load(open(os.path.join(run, "checkpoint", "meta.json")))
        level = interceptor_rate(run, evals[0]["episodes"])
        k = next((k for k, e in enumerate(evals) if e["capture_rate"] >= level), None)
        first = None if k is None else evals[k]
        later = evals[k + 1:] if k is not None else []
        stay = sum(e["capture_rate"] >= level for e in later) / len(later) if later else None
        first_row = json.loads(open(os.path.join(run, "episodes.jsonl")).readline())
        name = re.sub(r"-s\d+$", "", os.path.basename(run.rstrip("/")))
        groups[(meta["algorithm"], name)].append((first, level, meta["wall_s"], stay, first_row["wall_s"], evals[0]["episodes"]))
    print("| algorithm | runs | evaluation episodes | interceptor on them | reached (runs) | wall s to reach | of which cloning | env steps to reach | later evaluations at or above | whole run wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (algo, name), rows in sorted(groups.items()):
        reached = [r for r in rows if r[0] is not None]
        rng = lambda xs, f: ("%s-%s" % (f(min(xs)), f(max(xs)))) if xs else "-"
        stays = [r[3] for r in reached if r[3] is not None]
        print("| %s | %s | %d | %.3f | %d of %d | %s | %s | %s | %s | %s |" % (
            algo, name, rows[0][5], rows[0][1], len(reached), len(rows),
            rng([r[0]["wall_s"] for r in reached if r[0].get("wall_s") is not None], lambda x: "%.0f" % x),
            rng([r[4] for r in rows], lambda x: "%.0f" % x),
            rng([r[0]["env_steps"] for r in reached], lambda x: "%.2gM" % (x / 1e6)),
            rng(stays, lambda x: "%.0f %%" % (100 * x)),
            rng([r[2] for r in rows], lambda x: "%.0f" % x)))


if __name__ == "__main__":
    main()
