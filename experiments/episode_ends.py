#!/usr/bin/env python3
"""How episodes end, from trajectory files written by `pursuit eval --trajectories FILE`.

    experiments/episode_ends.py FILE [FILE ...]

For each file, one JSON line: episodes, successes, truncations, failures split by who left
the field on the last step (an evader, a pursuer, or both), the mean episode length and the
number of episodes over within 5 steps (UAVs spawned at an edge heading out).
"""
import json
import sys


def ends(path):
    counts = {"success": 0, "truncated": 0, "evader_left": 0, "pursuer_left": 0, "both_left": 0}
    lengths = []
    field, last = None, None
    for line in open(path):
        row = json.loads(line)
        if row["kind"] == "header":
            field, last = (row["width"], row["height"]), None
        elif row["kind"] == "step":
            last = row
        elif row["kind"] == "end":
            lengths.append(row["steps"])
            if row["outcome"] != "failure":
                counts[row["outcome"]] += 1
                continue
            out = {
                a["id"][0]
                for a in last["agents"]
                if a.get("active", True)
                and not (0.0 <= a["x"] <= field[0] and 0.0 <= a["y"] <= field[1])
            }
            key = {frozenset("e"): "evader_left", frozenset("p"): "pursuer_left"}.get(
                frozenset(out), "both_left"
            )
            counts[key] += 1
    return {
        "file": path,
        "episodes": len(lengths),
        **counts,
        "mean_steps": round(sum(lengths) / max(len(lengths), 1), 1),
        "over_within_5_steps": sum(n <= 5 for n in lengths),
    }


if __name__ == "__main__":
    for p in sys.argv[1:]:
        print(json.dumps(ends(p)))
