"""The two-sided game's tables of docs/results.md and README.md ("The two-sided game", issue
32), rendered by results_tables.py from docs/results/data/robustness.json, which
`experiments/robustness.sh data` writes (`python3 experiments/robust_tables.py collect
runs/robust ROUNDS`) from that script's runs:

    duel-crossplay   the cross-play matrix grouped by algorithm (MADDPG, M3DDPG, the league;
                     the interceptor and random as rows, the scripted flee evader as a column)
    duel-exits       the learned evaders' exits: the most episodes with an exit against any
                     pursuer row, and the interceptor against them beside the flee evader
    duel-worst       each group's worst case under `pursuit exploit` (final scores)
    duel-paired      M3DDPG minus MADDPG, seed by seed, on each side's worst case
    league           the leagues' exploitability and value per iteration
    league-budget    one iteration at full size (1000-round responses) alone on one core
    duel-worst-3000, duel-paired-3000, league-3000
                     the same from robustness-3000.json: M3DDPG at 3000 rounds against
                     leagues of a 1000-round start and two iterations of 500-round responses
"""
import json
import os
import sys

import provenance
from stats import markdown_table as _table, mean_ci

GROUPS = (("maddpg", "MADDPG"), ("m3ddpg", "M3DDPG"), ("league", "league (M3DDPG)"))
DATA = "robustness.json"


LARGER = "robustness-3000.json"


def load(root, name=DATA):
    """A robustness data file's content, or None where the step has not written it yet."""
    path = os.path.join(root, name)
    if not os.path.isfile(path):
        return None
    return provenance.load_json(path)


def group(side):
    """A row's or column's group: maddpg, m3ddpg or league for a folder, else the baseline."""
    name = os.path.basename(side.rstrip("/"))
    return name.rsplit("-s", 1)[0] if os.path.dirname(side) else name


def seed_of(side):
    return int(os.path.basename(side.rstrip("/")).rsplit("-s", 1)[1])


def _pm(values):
    m, h = mean_ci(values)
    return f"{m:.3f}" if len(values) < 2 else f"{m:.3f} ± {h:.3f}"


def _label(g):
    return dict(GROUPS, scripted="scripted interceptor", random="random", flee="scripted flee evader").get(g, g)


def crossplay(d):
    c = d.robust["crossplay"]
    rows_of, cols_of = {}, {}
    for i, p in enumerate(c["pursuers"]):
        rows_of.setdefault(group(p), []).append(i)
    for j, e in enumerate(c["evaders"]):
        cols_of.setdefault(group(e), []).append(j)
    rows = []
    def per_run(rs, cs):
        # The cells of one run are not independent (its pursuers meet every column): the
        # interval is over per-run means, the pursuer runs' when the row group has several,
        # else the evader runs' (a baseline row against a group of runs).
        if len(rs) >= 2:
            return [sum(c["caught"][i][j] for j in cs) / len(cs) for i in rs]
        return [sum(c["caught"][i][j] for i in rs) / len(rs) for j in cs]

    for g, rs in rows_of.items():
        cells = [_pm(per_run(rs, cs)) for cs in cols_of.values()]
        own = [c["caught"][i][c["evaders"].index(c["pursuers"][i])] for i in rs if c["pursuers"][i] in c["evaders"]]
        rows.append([_label(g)] + cells + [_pm(own) if own else ""])
    header = ["pursuers \\\\ evaders"] + [_label(h) for h in cols_of] + ["own pairing"]
    note = (f"\n\n({c['episodes']} episodes of seed {c['seed']} per cell; mean ± 95 % interval (Student's t) "
            f"over per-run means: the pursuer runs' of a row group of runs, else the evader runs'; "
            f"{d.robust['rounds']} training rounds per run.)")
    return _table(header, rows) + note


def exits(d):
    c = d.robust["crossplay"]
    scripted = c["pursuers"].index("scripted")
    flee = c["evaders"].index("flee")
    rows = []
    for g, label in GROUPS:
        cols = [j for j, e in enumerate(c["evaders"]) if group(e) == g]
        if not cols:
            continue
        worst = [max(c["exit_episodes"][i][j] for i in range(len(c["pursuers"]))) for j in cols]
        by_interceptor = [c["caught"][scripted][j] for j in cols]
        rows.append([label, len(cols), f"{max(worst):.3f}", _pm(by_interceptor),
                     sum(v <= c["caught"][scripted][flee] for v in by_interceptor)])
    rows.append(["scripted flee evader", 1, f"{max(c['exit_episodes'][i][flee] for i in range(len(c['pursuers']))):.3f}",
                 f"{c['caught'][scripted][flee]:.3f}", ""])
    return _table(["evaders", "runs", "most episodes with an exit, any pursuer row", "caught by the interceptor",
                   "runs caught no more than the flee evader"], rows)


def _exploits(r, g, side):
    return sorted((e for e in r["exploits"] if group(e["run"]) == g and e["side"] == side),
                  key=lambda e: seed_of(e["run"]))


def worst(d, r=None):
    r = r or d.robust
    rows = []
    for side in ("pursuers", "evaders"):
        for g, label in GROUPS:
            got = _exploits(r, g, side)
            if not got:
                continue
            rounds = [e["rounds"] for e in got]
            plateau = sum(e["stopped_by"] == "plateau" for e in got)
            rows.append([side, label, len(got), _pm([e["score_against_own_opponent"] for e in got]),
                         _pm([e["final_score"] for e in got]), _pm([found(e) for e in got]),
                         f"{max(e['final_score_interval'] for e in got):.3f}",
                         f"{min(rounds)} - {max(rounds)} ({plateau} by the plateau rule)"])
    note = ("\n\n(The frozen side's share of the game: pursuers, the evaders caught; evaders, the evaders that "
            "lasted. `pursuit exploit` trains a fresh MADDPG opponent until 3 periodic evaluations, every 100 "
            f"rounds, gain no more than 0.02, or {max(e['episodes'] for e in r['exploits'])} rounds; its final score "
            "is on 500 episodes of seed 1000000, the episodes of the own-partner score too. The worst found is the "
            "lower of the two, per run.)")
    return _table(["frozen side", "trained by", "runs", "against its own partner", "against the exploiter",
                   "worst found", "largest single-run interval", "exploiter rounds"], rows) + note


def found(e):
    """The worst case found for one run's side: the lower of its scores against its own
    training partner and against the trained exploiter (500 episodes of one seed each)."""
    return min(e["score_against_own_opponent"], e["final_score"])


def paired(d, r=None):
    r = r or d.robust
    rows = []
    for measure, score in (("against the exploiter", lambda e: e["final_score"]), ("worst found", found)):
        for side in ("pursuers", "evaders"):
            for (a, la), (b, lb) in ((("maddpg", "MADDPG"), ("m3ddpg", "M3DDPG")),
                                     (("m3ddpg", "M3DDPG"), ("league", "league"))):
                first = {seed_of(e["run"]): score(e) for e in _exploits(r, a, side)}
                second = {seed_of(e["run"]): score(e) for e in _exploits(r, b, side)}
                seeds = sorted(set(first) & set(second))
                if len(seeds) < 2:
                    continue
                diffs = [second[s] - first[s] for s in seeds]
                m, h = mean_ci(diffs)
                verdict = "neither" if abs(m) <= h else (lb if m > 0 else la)
                rows.append([side, measure, f"{lb} - {la}", len(seeds), f"{m:+.3f} ± {h:.3f}", verdict])
    return _table(["side", "score", "difference", "seeds", "mean paired difference ± 95 %",
                   "more robust at this power"], rows)


def league(d, r=None):
    r = r or d.robust
    rows = []
    for name, entry in sorted(r["leagues"].items()):
        for r in entry["rows"]:
            rows.append([name, r["iteration"], r["members"], f"{r['value']:.3f}", f"{r['pursuer_gain']:+.3f}",
                         f"{r['evader_gain']:+.3f}", f"{r['exploitability']:+.3f}", f"{r['wall_s']:.0f}"])
    return _table(["league", "iteration", "members per side", "meta-game value", "pursuers' gain", "evaders' gain",
                   "exploitability estimate", "wall s"], rows)


def budget(d):
    t = d.robust.get("timing")
    if not t:
        return "(no timing league: `experiments/robustness.sh timing`)"
    r = t["rows"][0]
    return _table(["responses", "payoff cells", "iteration wall s, one core", "the start's wall s", "pursuers' gain",
                   "evaders' gain"],
                  [[f"2 x {t['state']['request']['episodes']} rounds", len(r["payoff"]) * 2 - 1, f"{r['wall_s']:.0f}",
                    f"{t['start_wall_s']:.0f} ({t['state']['request']['init_episodes']} rounds)",
                    f"{r['pursuer_gain']:+.3f}", f"{r['evader_gain']:+.3f}"]])


TABLES = {
    "duel-crossplay": crossplay,
    "duel-exits": exits,
    "duel-worst": worst,
    "duel-paired": paired,
    "league": league,
    "league-budget": budget,
    "duel-worst-3000": lambda d: worst(d, d.robust_larger),
    "duel-paired-3000": lambda d: paired(d, d.robust_larger),
    "league-3000": lambda d: league(d, d.robust_larger),
}


def collect(folder, rounds, data_file=DATA):
    """robustness.sh's runs into docs/results/data/DATA_FILE (written whole); the cross-play
    matrix where that step ran."""
    table = None
    if os.path.isfile(os.path.join(folder, "crossplay.json")):
        with open(os.path.join(folder, "crossplay.json")) as f:
            table = json.load(f)
    exploits = []
    root = os.path.join(folder, "exploit")
    for name in sorted(os.listdir(root)):
        path = os.path.join(root, name, "exploit.json")
        if os.path.isfile(path):
            with open(path) as f:
                exploits.append(json.load(f))
    leagues = {}
    for name in sorted(n for n in os.listdir(folder) if n.startswith("league-s")):
        state = os.path.join(folder, name, "league.json")
        if os.path.isfile(state):
            with open(state) as f, open(os.path.join(folder, name, "league.jsonl")) as g:
                leagues[name] = {"state": json.load(f), "rows": [json.loads(l) for l in g if l.strip()]}
    timing = None
    timed = os.path.join(folder, "timing-league")
    if os.path.isfile(os.path.join(timed, "league.jsonl")):
        with open(os.path.join(timed, "league.json")) as f, open(os.path.join(timed, "league.jsonl")) as g:
            timing = {"state": json.load(f), "rows": [json.loads(l) for l in g if l.strip()]}
        with open(os.path.join(timed, "init", "episodes.jsonl")) as f:
            timing["start_wall_s"] = json.loads(f.readlines()[-1])["wall_s"]
    out = os.path.join(os.path.dirname(__file__), "..", "docs", "results", "data", data_file)
    with open(out + ".partial", "w") as f:
        # The binary's record (experiments/seeds.sh's PROVENANCE), for the tables' footnotes.
        provenance_record = json.loads(os.environ["PROVENANCE"]) if os.environ.get("PROVENANCE", "-") != "-" else None
        json.dump({"rounds": int(rounds), "crossplay": table, "exploits": exploits, "leagues": leagues,
                   "timing": timing, "provenance": provenance_record}, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(out + ".partial", out)


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5) or sys.argv[1] != "collect":
        sys.exit("usage: robust_tables.py collect RUNS_FOLDER ROUNDS [DATA_FILE]")
    collect(*sys.argv[2:])
