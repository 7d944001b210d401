#!/usr/bin/env python3
"""How the pursuers steer, from trajectory files written by `pursuit eval --trajectories FILE`.

    experiments/turning.py FILE [FILE ...]

For each file, one JSON line: the pursuer steps counted, the mean absolute heading change per
step in degrees, and the share of steps that reverse a turn of more than 0.3 rad (17 degrees)
with another such turn the next step: a zigzag about the heading the pursuer means to hold.
"""
import json
import math
import sys


def headings(path):
    """Yields each pursuer's heading sequence, episode by episode."""
    ids, rows = [], []
    for line in open(path):
        row = json.loads(line)
        if row["kind"] == "header":
            ids, rows = [p["id"] for p in row["pursuers"]], []
        elif row["kind"] == "step":
            rows.append({a["id"]: a["heading"] for a in row["agents"]})
        elif row["kind"] == "end":
            for pid in ids:
                yield [r[pid] for r in rows]


def turning(path, big=0.3):
    steps = flips = 0
    total = 0.0
    for h in headings(path):
        turns = [math.remainder(b - a, 2 * math.pi) for a, b in zip(h, h[1:])]
        for a, b in zip(turns, turns[1:]):
            steps += 1
            total += abs(a)
            flips += a * b < 0 and abs(a) > big and abs(b) > big
    return {
        "file": path,
        "pursuer_steps": steps,
        "mean_turn_deg": round(math.degrees(total / max(steps, 1)), 2),
        "zigzag_share": round(flips / max(steps, 1), 4),
    }


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for path in sys.argv[1:]:
        print(json.dumps(turning(path)))
