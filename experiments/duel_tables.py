"""The two-sided game's tables from experiments/duel-eval.sh's output: the cross-play matrix
grouped by algorithm (mean and 95 % interval over pairs of runs) and each algorithm's worst
case (mean and interval over its runs), as markdown.

    python3 experiments/duel_tables.py runs/duel
"""

from __future__ import annotations

import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from stats import mean_ci as mean_interval  # noqa: E402


def main(folder: str) -> None:
    root = pathlib.Path(folder)
    table = json.loads((root / "crossplay.json").read_text())
    cells = {(g["pursuers"], g["evaders"]): g for g in table["groups"]}
    rows = [p for p in ("maddpg", "m3ddpg", "scripted", "random") if any(k[0] == p for k in cells)]
    cols = [e for e in ("maddpg", "m3ddpg", "mix") if any(k[1] == e for k in cells)]
    print(f"Caught rate, {table['episodes']} episodes of seed {table['seed']} per pairing; rows: pursuers, columns: evaders\n")
    print("| pursuers \\\\ evaders | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for p in rows:
        out = []
        for e in cols:
            g = cells.get((p, e))
            out.append("" if g is None else f"{g['mean']:.3f} ± {g['interval']:.3f} ({g['cells']})")
        print(f"| {p} | " + " | ".join(out) + " |")
    exploits = [json.loads(p.read_text()) for p in sorted((root / "exploit").glob("*/exploit.json"))]
    if not exploits:
        return
    print("\nWorst case (`pursuit exploit`): the frozen side's score against its own training partner and against a fresh opponent trained against it\n")
    print("| algorithm | side | runs | against own partner | worst case |")
    print("|---|---|---:|---:|---:|")
    for algo in ("maddpg", "m3ddpg"):
        for side in ("pursuers", "evaders"):
            group = [e for e in exploits if pathlib.Path(e["run"]).name.startswith(algo + "-") and e["side"] == side]
            if not group:
                continue
            own = mean_interval([e["score_against_own_opponent"] for e in group])
            worst = mean_interval([e["worst_case"] for e in group])
            print(f"| {algo} | {side} | {len(group)} | {own[0]:.3f} ± {own[1]:.3f} | {worst[0]:.3f} ± {worst[1]:.3f} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/duel")
