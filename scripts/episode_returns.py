#!/usr/bin/env python3
"""The team's return per episode, from trajectory files written by `pursuit eval --trajectories`.

    scripts/episode_returns.py [--gamma G] FILE [FILE ...]

For each file, one JSON line: episodes, the mean global return (every pursuer's reward
summed over the episode) undiscounted and discounted by G (default 0.98, Table 1's), in the
env's reward units. Run it on two policies' files of the same episodes to see which one the
reward ranks first; `pursuit eval` prints their capture rates.
"""
import argparse
import json


def returns(path, gamma):
    plain, discounted = [], []
    total = weighted = 0.0
    t = 0
    for line in open(path):
        row = json.loads(line)
        if row["kind"] == "header":
            total = weighted = 0.0
            t = 0
        elif row["kind"] == "step" and row.get("rewards"):
            r = sum(row["rewards"].values())
            total += r
            weighted += gamma**t * r
            t += 1
        elif row["kind"] == "end":
            plain.append(total)
            discounted.append(weighted)
    if not plain:
        raise SystemExit(f"{path}: no complete episode (is it a `pursuit eval --trajectories` file?)")
    return {
        "file": path,
        "episodes": len(plain),
        "mean_return": round(sum(plain) / len(plain), 1),
        "mean_discounted_return": round(sum(discounted) / len(discounted), 1),
        "gamma": gamma,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gamma", type=float, default=0.98)
    parser.add_argument("files", nargs="+")
    args = parser.parse_args()
    if not 0.0 < args.gamma <= 1.0:
        raise SystemExit(f"--gamma must be in (0, 1], got {args.gamma}")
    for path in args.files:
        print(json.dumps(returns(path, args.gamma)))


if __name__ == "__main__":
    main()
