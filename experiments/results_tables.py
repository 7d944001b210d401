#!/usr/bin/env python3
"""Renders the results tables of README.md, docs/results.md and docs/training.md from the raw
results committed under docs/results/data/ (experiments/results-runs.sh makes them).

    experiments/results_tables.py           # rewrite every table in place
    experiments/results_tables.py --check   # fail when a table and its data disagree

A table lives in a document between two marker lines,

    <!-- table: NAME (experiments/results_tables.py; do not edit by hand) -->
    ...
    <!-- /table -->

and NAME is one of TABLES below. `--check` renders every table again and fails when one
differs from the text between its markers, when a marker names no table, and when the prose
of a table's own section repeats one of its rates (a number with three decimals, such as
0.385, that is not an interval's half-width): prose cites the table instead, so that every
number has one home.

Every evaluation is on the report seed of experiments/seeds.toml, which no choice reads.
A learner's capture rate is the mean over its training runs, with the half-width of a 95 %
interval that resamples both the runs and the shared episodes (stats.runs_and_episodes); a
baseline's resamples its episodes (stats.episodes); a difference on the same episodes is
paired (stats.paired). Under every table a line names the builds its rows come from
(provenance.py) and says when they are on the development seed's episodes instead (data made
before the seeds' roles were set apart, to be remade by experiments/results-runs.sh); rows
of a binary built from uncommitted code are refused.
"""
import argparse
import json
import os
import re
import sys

import stats
from stats import markdown_table as table, mean_ci
import provenance
import robust_tables
import swarm_tables

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "docs", "results", "data")
DOCUMENTS = ["README.md", "docs/results.md", "docs/training.md", "docs/python.md", "docs/defaults.md", "docs/pso.md"]
PRESETS = ["paper-4v2", "paper-2v2", "paper-4v2-inward"]
STRATEGIES = ["mix", "straight", "curve", "intelligent"]


def _seed(section, key):
    """A seed of experiments/seeds.toml (read by hand: tomllib is Python 3.11+)."""
    current = None
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "seeds.toml")) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line.startswith("["):
                current = line.strip("[]")
            elif current == section and line.split("=")[0].strip() == key:
                return line.split("=", 1)[1].strip()
    raise KeyError(f"seeds.toml has no {section}.{key}")


EVAL_SEED = _seed("report", "eval_seed")
# The development seed: the data made before the roles were set apart (issue 42) is on its
# episodes. A table reads it only where the report seed's rows are not there yet, and says so.
LEGACY_SEED = _seed("development", "eval_seed")
_seeds_read = set()
# The periodic evaluations' own episodes (crates/learn/src/run/evaluation.rs).
PERIODIC_SEED = str(0x5EED_E7A1_0000_0001)
INTERCEPTOR = "scripted"
# The bars configs/best was set to pass (docs/training.md, "Five seeds, and the bars"): the
# interceptor's capture rate on the same episodes plus this margin.
BAR_MARGINS = {
    ("paper-4v2", "mix"): 0.025,
    ("paper-4v2", "straight"): 0.03,
    ("paper-4v2-inward", "mix"): 0.07,
    ("paper-4v2-inward", "straight"): 0.08,
    ("paper-2v2", "mix"): 0.024,
}

START = re.compile(r"^<!-- table: ([a-z0-9-]+) \(experiments/results_tables\.py; do not edit by hand\) -->$")
END = "<!-- /table -->"
RATE = re.compile(r"(?<![\d.])0\.\d{3}(?!\d)")


read_jsonl = provenance.load_jsonl


class Data:
    """The committed raw results, indexed."""

    def __init__(self, root=DATA):
        self.other_bounds = []
        self.baselines = {}
        for name in ("baselines.jsonl", "unseen-baselines.jsonl"):
            path = os.path.join(root, name)
            for d in read_jsonl(path) if os.path.isfile(path) else []:
                self.baselines[(d["preset"], d["policy"], str(d["seed"]), d["strategy"], d["episodes"])] = d
        self.bounds = {}
        for d in read_jsonl(os.path.join(root, "bounds.jsonl")):
            if (d["seed"], d["episodes"]) in ((int(EVAL_SEED), 500), (int(LEGACY_SEED), 500)):
                # The report seed's row wins over the development seed's.
                key = (d["preset"], d["strategy"])
                if key not in self.bounds or d["seed"] == int(EVAL_SEED):
                    self.bounds[key] = d
            else:
                self.other_bounds.append(d)
        def optional(name, load=read_jsonl, missing=()):
            """A data file's contents, or `missing` where no step has written it yet."""
            path = os.path.join(root, name)
            return load(path) if os.path.isfile(path) else missing

        load_json = provenance.load_json

        self.clone = optional("clone.jsonl")
        self.allocation = optional("allocation.jsonl")
        self.clone_unseen = optional("clone-unseen.jsonl")
        self.robust = robust_tables.load(root)
        self.robust_larger = robust_tables.load(root, robust_tables.LARGER)
        self.speed = optional("speed.jsonl")
        self.speed_compare = {}
        for name in ("numpy", "python", "torch", "avx512", "runs"):
            compare = optional(f"speed-{name}.json", load_json, None)
            if compare is not None:
                self.speed_compare[name] = compare
        self.swarm = swarm_tables.load(root)
        self.runs = {}
        runs_dir = os.path.join(root, "runs")
        for name in sorted(os.listdir(runs_dir)):
            if name.endswith(".jsonl"):
                self.runs[name[: -len(".jsonl")]] = read_jsonl(os.path.join(runs_dir, name))

    def baseline_row(self, preset, policy, strategy, seed=None, episodes=500):
        """A baseline's line: on the report seed's episodes, else (older data) the
        development seed's, or on ``seed``'s."""
        for s in [seed] if seed is not None else [EVAL_SEED, LEGACY_SEED]:
            key = (preset, policy, s, strategy, episodes)
            if key in self.baselines:
                _seeds_read.add(s)
                return self.baselines[key]
        raise KeyError((preset, policy, seed or EVAL_SEED, strategy, episodes))

    def has_baseline(self, preset, policy, strategy, episodes=500):
        return any((preset, policy, s, strategy, episodes) in self.baselines for s in (EVAL_SEED, LEGACY_SEED))

    def baseline(self, preset, policy, strategy, seed=None, episodes=500):
        return self.baseline_row(preset, policy, strategy, seed, episodes)["capture_rate"]

    def base(self, preset, policy, strategy):
        """A baseline's capture rate as a table shows it, with its episodes' interval when the
        line has its per-episode captures."""
        row = self.baseline_row(preset, policy, strategy)
        if row.get("episode_captures") is None:
            return f"{row['capture_rate']:.3f}"
        m, lo, hi = stats.episodes(stats.shares(row))
        return f"{m:.3f} ± {(hi - lo) / 2:.3f}"

    def group(self, experiment, preset, algorithm=None, seeds=None):
        """The runs of one preset (and algorithm), by seed."""
        return {
            r["seed"]: r
            for r in self.runs[experiment]
            if r["preset"].split("/")[-1] == preset
            and (algorithm is None or r["algorithm"] == algorithm)
            and (seeds is None or r["seed"] in seeds)
        }


def evaluation(run, strategy, seed=None, suffix=""):
    """A run's evaluation line: on the report seed's episodes, else (older data) the
    development seed's; ``suffix`` "-last" for the last checkpoint's."""
    for s in [seed] if seed is not None else [EVAL_SEED, LEGACY_SEED]:
        if s + suffix in run["evals"]:
            _seeds_read.add(s)
            return next(e for e in run["evals"][s + suffix] if e["strategy"] == strategy)
    raise KeyError(f"{run['run']}: no evaluation on seed {EVAL_SEED}{suffix}")


def has_evaluation(run, suffix=""):
    return any(s + suffix in run["evals"] for s in (EVAL_SEED, LEGACY_SEED))


def rates(runs, strategy, key="capture_rate", seed=None):
    return [evaluation(r, strategy, seed)[key] for _, r in sorted(runs.items())]


def _shares(runs, strategy, suffix=""):
    """Each run's per-episode capture shares, or None where a line lacks them (older data)."""
    lines = [evaluation(r, strategy, suffix=suffix) for _, r in sorted(runs.items())]
    if not lines or any(e.get("episode_captures") is None for e in lines):
        return None
    return [stats.shares(e) for e in lines]


def rate_pm(runs, strategy):
    """A learner's capture rate over its runs: mean ± the half-width of the interval that
    resamples runs and episodes; older data without per-episode captures, Student's t over
    the runs."""
    shares = _shares(runs, strategy)
    if shares is None:
        return pm(rates(runs, strategy))
    m, lo, hi = stats.runs_and_episodes(shares)
    return f"{m:.3f} ± {(hi - lo) / 2:.3f}"


def paired_pm(runs, reference, strategy):
    """The paired difference runs - reference on the same episodes, signed: ``reference``
    another group of runs (paired by seed) or a baseline line; None without per-episode data."""
    shares = _shares(runs, strategy)
    if "capture_rate" in reference:
        other = stats.shares(reference) if reference.get("episode_captures") is not None else None
    else:
        common = sorted(set(runs) & set(reference))
        shares = _shares({s: runs[s] for s in common}, strategy)
        other = _shares({s: reference[s] for s in common}, strategy)
    if shares is None or other is None:
        return None
    m, lo, hi = stats.paired(shares, other)
    return f"{m:+.3f} ± {(hi - lo) / 2:.3f}"


def pm(values):
    m, h = mean_ci(values)
    return f"{m:.3f} ± {h:.3f}"


def wall_range(runs):
    walls = [r["wall_s"] for r in runs.values()]
    return f"{min(walls):.0f}-{max(walls):.0f}"


FIVE = set(range(1, 6))


def headline(d):
    rows = []
    names = {"paper-4v2": "paper-4v2 (Table 1)", "paper-2v2": "paper-2v2 (Table 1)",
             "paper-4v2-inward": "paper-4v2-inward (evaders spawn inward)"}
    for p in PRESETS:
        pso = d.group("main", p, "pso-m3ddpg", FIVE)
        rows.append([
            names[p],
            d.base(p, 'random', 'mix'),
            d.base(p, INTERCEPTOR, 'mix'),
            d.base(p, 'planner', 'mix'),
            d.base(p, 'search', 'mix'),
            rate_pm(d.group("main", p, "m3ddpg", FIVE), "mix"),
            rate_pm(pso, "mix") if pso else "-",
            rate_pm(d.group("best", p), "mix"),
            f"{d.bounds[(p, 'straight')]['bound']:.3f} / {d.bounds[(p, 'curve')]['bound']:.3f}",
        ])
    return table(["preset", "random", "scripted interceptor", "planner", "search", "M3DDPG", "PSO-M3DDPG",
                  "MAPPO, `configs/best`", "exit-aware bound (straight / curve)"], rows)


def presets(d):
    rows = []
    for p in PRESETS:
        for algo in ("m3ddpg", "pso-m3ddpg"):
            runs = d.group("main", p, algo, FIVE)
            if not runs:
                continue
            for s in STRATEGIES:
                cap = rates(runs, s)
                rnd, scr = d.baseline(p, "random", s), d.baseline(p, INTERCEPTOR, s)
                gap = (mean_ci(cap)[0] - rnd) / (scr - rnd)
                wall = sum(r["wall_s"] for r in runs.values()) / len(runs)
                rows.append([p, f"{algo} ({len(runs)} seeds)", s, rate_pm(runs, s), pm(rates(runs, s, "success_rate")),
                             f"{rnd:.3f} / {scr:.3f}", f"{gap:.2f}", f"{wall:.0f}"])
    return table(["preset", "algorithm", "strategy", "capture", "success", "random / scripted capture",
                  "gap closed", "wall s"], rows)


def estimate(b):
    """A bound line's turn-aware estimate (named `turn_aware` in lines made before issue 42)."""
    return b["turn_aware_estimate"] if "turn_aware_estimate" in b else b["turn_aware"]


def bound(d):
    rows = []
    for p in PRESETS:
        for s in ("straight", "curve"):
            b = d.bounds[(p, s)]
            rows.append([p, s, f"{b['bound']:.3f} / {estimate(b):.3f}",
                         f"{b['removed_by_exit_rule']} / {b['removed_by_exit_rule_turn_aware']} of {b['evaders']}",
                         d.base(p, INTERCEPTOR, s), d.base(p, 'planner', s),
                         d.base(p, 'search', s), rate_pm(d.group('main', p, 'm3ddpg', FIVE), s)])
    return table(["preset", "strategy", "bound / turn-aware estimate", "evaders the exit rule removed", "interceptor", "planner",
                  "search", "M3DDPG (5 seeds)"], rows)


# The exit-aware bound as estimated outside the project (issue 30: its own 600 episodes of the
# Table 1 spawn, straight evaders), turn-free and turn-aware.
OUTSIDE_BOUND = {"paper-4v2": (0.501, 0.478), "paper-2v2": (0.303, 0.285)}


def bound_samples(d):
    rows = []
    for b in sorted(d.other_bounds, key=lambda b: PRESETS.index(b["preset"])):
        outside = OUTSIDE_BOUND.get(b["preset"])
        rows.append([b["preset"], b["strategy"], b["episodes"], b["seed"], f"{b['bound']:.3f} / {estimate(b):.3f}",
                     f"{outside[0]:.3f} / {outside[1]:.3f}" if outside else ""])
    return table(["preset", "strategy", "episodes", "seed", "bound / turn-aware estimate", "outside estimate (600 episodes)"], rows)


def planner(d):
    rows = []
    for p in PRESETS:
        for policy, label in (("random", "random"), (INTERCEPTOR, "interceptor"),
                              ("scripted-exit-aware", "exit-aware interceptor"), ("planner", "planner"),
                              ("search", "search")):
            rows.append([p, label] + [d.base(p, policy, s) for s in ("straight", "curve", "intelligent", "mix")])
    return table(["preset", "policy", "straight", "curve", "intelligent", "mix"], rows)


def allocation_rules(d):
    """The scripted interceptor under eq. 4 as printed and under the rotation-invariant rule
    (results-runs.sh allocation): mix, each with its episodes' interval, and the paired
    difference on the same episodes."""
    by = {(r["preset"], r["rule"]): r for r in d.allocation}
    rows = []
    for p in sorted({p for p, _ in by}, key=lambda p: (p.endswith("inward"), p)):
        eq4, inv = by[(p, "paper-eq4")], by[(p, "rotation-invariant")]
        cell = lambda r: f"{r['capture_rate']:.3f} ± {(lambda m, lo, hi: (hi - lo) / 2)(*stats.episodes(stats.shares(r))):.3f}"
        m, lo, hi = stats.paired(stats.shares(inv), stats.shares(eq4))
        rows.append([p, f"{eq4['success_rate']:.3f}", cell(eq4), f"{inv['success_rate']:.3f}", cell(inv),
                     f"{m:+.3f} ± {(hi - lo) / 2:.3f}"])
    return table(["preset", "eq. 4 success", "eq. 4 capture", "rotation-invariant success",
                  "rotation-invariant capture", "capture difference (paired)"], rows)


def interceptor_outcomes(d):
    """How episodes end for the scripted interceptor and random pursuers, per strategy."""
    rows = []
    for p in PRESETS:
        for s in STRATEGIES:
            for policy, label in ((INTERCEPTOR, "interceptor"), ("random", "random")):
                r = d.baseline_row(p, policy, s)
                steps = r["mean_steps_to_success"]
                rows.append([p, s, label, f"{r['success_rate']:.3f}", d.base(p, policy, s), f"{r['failure_rate']:.3f}",
                             f"{r['truncated_rate']:.3f}", "-" if steps is None else f"{steps:.0f}"])
    return table(["preset", "strategy", "policy", "success", "capture", "failure", "truncated",
                  "mean steps to success"], rows)


def ceiling(d, g):
    """Every scripted policy, configs/best's learner (the presets: five seeds; the unseen
    scenarios: configs/best/paper-4v2's learner carried over, three seeds) and the exit-aware
    bound on scenario g, per strategy, on the same 500 episodes per strategy of seed 1000000."""
    rows = []
    strategies = ("straight", "curve", "intelligent", "mix")
    for policy, label in (("random", "random"), (INTERCEPTOR, "interceptor"), ("planner", "planner"),
                          ("belief-planner", "belief planner (the search's first candidate)"),
                          ("search", "search"), ("search-oracle", "search told the manoeuvres (reference)")):
        # The oracle reference is evaluated on the presets only (results-runs.sh).
        if policy != "search-oracle" or d.has_baseline(g, policy, "mix"):
            rows.append([label] + [d.base(g, policy, s) for s in strategies])
    runs = d.group("best", g) if g in PRESETS else d.group("best-unseen", "unseen-" + g)
    if runs:
        rows.append([f"configs/best learner ({len(runs)} seeds)"] + [rate_pm(runs, s) for s in strategies])
    if (g, "straight") in d.bounds:
        rows.append(["exit-aware bound / turn-aware estimate"] + [
            f"{d.bounds[(g, s)]['bound']:.3f} / {estimate(d.bounds[(g, s)]):.3f}" for s in ("straight", "curve")
        ] + ["", ""])
    return table(["policy", "straight", "curve", "intelligent", "mix"], rows)


def ten_seeds(d):
    rows = []
    for p in ("paper-4v2", "paper-2v2"):
        runs = d.group("main", p, "m3ddpg")
        cap = rates(runs, "mix")
        rnd, scr = d.baseline(p, "random", "mix"), d.baseline(p, INTERCEPTOR, "mix")
        rows.append([p, ", ".join(f"{c:.3f}" for c in cap), f"{len(cap)}", rate_pm(runs, "mix"), d.base(p, INTERCEPTOR, "mix"),
                     f"{(mean_ci(cap)[0] - rnd) / (scr - rnd):.2f}"])
    return table(["preset", "M3DDPG mix capture by seed", "seeds", "mean ± interval", "interceptor", "gap closed"], rows)


def pso_vs_m3ddpg(d):
    """Equal rounds: the final evaluation; equal env steps: each run's best periodic evaluation
    made within the smallest final env-step count of any run of the preset."""
    rows = []
    for p in ("paper-4v2", "paper-4v2-inward"):
        runs = {a: d.group("main", p, a, FIVE) for a in ("m3ddpg", "pso-m3ddpg")}
        budget = min(r["env_steps"] for rs in runs.values() for r in rs.values())
        final = {a: {s: evaluation(r, "mix")["capture_rate"] for s, r in rs.items()} for a, rs in runs.items()}
        at_budget = {a: {s: max(e["capture_rate"] for e in r["periodic"] if e["env_steps"] <= budget)
                         for s, r in rs.items()} for a, rs in runs.items()}
        periodic_episodes = runs["m3ddpg"][min(runs["m3ddpg"])]["periodic"][0]["episodes"]
        for label, by in ((f"equal rounds, final eval, 500 episodes", final),
                          (f"equal env steps ({budget}), periodic eval, {periodic_episodes} episodes", at_budget)):
            common = sorted(set(by["m3ddpg"]) & set(by["pso-m3ddpg"]))
            diff = mean_ci([by["pso-m3ddpg"][s] - by["m3ddpg"][s] for s in common])
            paired = paired_pm(runs["pso-m3ddpg"], runs["m3ddpg"], "mix") if by is final else None
            if by is final:
                cells = [rate_pm(runs["m3ddpg"], "mix"), rate_pm(runs["pso-m3ddpg"], "mix")]
            else:
                cells = [pm(list(by["m3ddpg"].values())), pm(list(by["pso-m3ddpg"].values()))]
            rows.append([p, label] + cells + [paired or f"{diff[0]:+.3f} ± {diff[1]:.3f}", len(common)])
    return table(["preset", "comparison", "M3DDPG capture", "PSO-M3DDPG capture", "PSO - M3DDPG", "seeds"], rows)


def best(d):
    rows = []
    for p in PRESETS:
        runs = d.group("best", p)
        rows.append([p] + [rate_pm(runs, s) for s in ("straight", "curve", "intelligent", "mix")] + [
            f"{d.baseline(p, INTERCEPTOR, 'straight'):.3f} / {d.baseline(p, INTERCEPTOR, 'mix'):.3f}",
            f"{d.baseline(p, 'planner', 'straight'):.3f} / {d.baseline(p, 'planner', 'mix'):.3f}",
            wall_range(runs)])
    return table(["preset", "straight", "curve", "intelligent", "mix", "interceptor straight / mix",
                  "planner straight / mix", "wall s per run"], rows)


def best_bars(d):
    rows = []
    for p in PRESETS:
        runs = d.group("best", p)
        for s in ("mix", "straight"):
            cap = rates(runs, s)
            scr, pl = d.baseline(p, INTERCEPTOR, s), d.baseline(p, "planner", s)
            margin = BAR_MARGINS.get((p, s))
            m = mean_ci(cap)[0]
            bar, met = ("", "") if margin is None else (f"{scr + margin:.3f}", "yes" if m >= scr + margin else "no")
            paired = paired_pm(runs, d.baseline_row(p, INTERCEPTOR, s), s) or f"{m - scr:+.3f}"
            rows.append([p, s, f"{rate_pm(runs, s)} ({len(cap)})", d.base(p, INTERCEPTOR, s), d.base(p, "planner", s),
                         paired, bar, met])
    return table(["preset", "strategy", "learner (seeds)", "interceptor", "planner", "margin (paired)", "bar", "met"],
                 rows)


def time_to_skill(d):
    """The first periodic evaluation at or above the interceptor's capture rate on the same
    periodic episodes (mix), its wall time (the clone's rounds, the first episode's wall time,
    in parentheses), and the share of the later evaluations that stay at or above it; then the
    same for the planner's level."""
    def span(xs, fmt="{:.0f}"):
        if not xs:
            return "-"
        low, high = fmt.format(min(xs)), fmt.format(max(xs))
        return low if low == high else f"{low}-{high}"

    def reach(runs, level):
        reached, stays, clones = [], [], []
        for r in runs.values():
            evals = r["periodic"]
            k = next((k for k, e in enumerate(evals) if e["capture_rate"] >= level), None)
            if k is None:
                continue
            reached.append(evals[k]["wall_s"])
            clones.append(r["first_episode_wall_s"])
            later = evals[k + 1:]
            if later:
                stays.append(sum(e["capture_rate"] >= level for e in later) / len(later))
        return reached, stays, clones

    rows = []
    for label, experiment, algorithm in (("M3DDPG", "main", "m3ddpg"), ("MAPPO, configs/best", "best", None)):
        for p in PRESETS:
            runs = d.group(experiment, p, algorithm, FIVE)
            episodes = runs[min(runs)]["periodic"][0]["episodes"]
            row = [label, p]
            for policy in (INTERCEPTOR, "planner"):
                level = d.baseline(p, policy, "mix", PERIODIC_SEED, episodes)
                reached, stays, clones = reach(runs, level)
                cloning = f" ({span(clones)})" if algorithm is None and reached else ""
                row += [f"{level:.3f}", f"{len(reached)} of {len(runs)}", span(reached) + cloning,
                        (span([100 * x for x in stays]) + " %") if stays else "-"]
            rows.append(row + [episodes, wall_range(runs)])
    return table(["learner", "preset", "interceptor", "reached", "wall s to reach (cloning)", "later at or above",
                  "planner", "reached", "wall s to reach (cloning)", "later at or above", "periodic episodes",
                  "whole run, wall s"], rows)


def clone(d):
    """The planner's DAgger clone (`pursuit clone --teacher planner`), evaluated on the
    learning table's episodes: mix per clone seed, and seed 1 per manoeuvre."""
    def rate(preset, seed, strategy):
        return next(c["stats"]["capture_rate"] for c in d.clone if c["preset"] == preset and c["seed"] == seed
                    and c["policy"] == "clone" and c["stats"]["strategy"] == strategy)

    rows = []
    for p in PRESETS:
        seeds = sorted({c["seed"] for c in d.clone if c["preset"] == p})
        rows.append([p, ", ".join(f"{rate(p, s, 'mix'):.3f}" for s in seeds),
                     " / ".join(f"{rate(p, seeds[0], s):.3f}" for s in ("straight", "curve", "intelligent"))])
    return table(["preset", "clone mix (seeds 1-3)", "clone straight / curve / intelligent (seed 1)"], rows)


ABLATION = [
    ("all", "every change on (the preset defaults)"),
    ("paper_obs", "Fig. 10's world-frame observation instead of the egocentric one"),
    ("no_realloc", "no re-allocation after a capture"),
    ("separate_nets", "one actor and critic per pursuer instead of shared"),
    ("global_critic", "critic sees all observations, not its own"),
    ("paper_reward_rules", "r_final to the captor only, r_bound for own exits only"),
    ("no_danger_ramp", "d_safe = d_danger = 5 m (collision penalty only)"),
    ("no_td3", "one critic, no target smoothing, no actor delay"),
    ("one_step", "1-step instead of 3-step returns"),
    ("unscaled_reward", "reward_scale 1 instead of 0.1"),
    ("none", "all of the above off at once (the learner before the learning work, last checkpoint)"),
]


def ablation(d):
    """M3DDPG at 1000 rounds, one default switched off at a time: mix capture and success,
    the difference to `all` paired by seed, and the gap closed."""
    rows = []
    for p in ("paper-4v2", "paper-4v2-inward"):
        variants = {}
        for r in d.runs["ablation"]:
            if r["preset"] == p:
                variant = r["run"][len(p) + 1:].rsplit("-s", 1)[0]
                variants.setdefault(variant, {})[r["seed"]] = r
        rnd, scr = d.baseline(p, "random", "mix"), d.baseline(p, INTERCEPTOR, "mix")
        reference = variants["all"]
        for variant, what in ABLATION:
            if what is None or variant not in variants:
                continue
            runs = variants[variant]
            cap = rates(runs, "mix")
            common = sorted(set(runs) & set(reference))
            if variant == "all":
                diff = "-"
            else:
                m, h = mean_ci([evaluation(runs[s], "mix")["capture_rate"] - evaluation(reference[s], "mix")["capture_rate"]
                                for s in common])
                diff = paired_pm(runs, reference, "mix") or f"{m:+.3f} ± {h:.3f}"
            rows.append([p, f"{variant}: {what}", len(runs), rate_pm(runs, "mix"), pm(rates(runs, "mix", "success_rate")), diff,
                         f"{(mean_ci(cap)[0] - rnd) / (scr - rnd):.2f}"])
    return table(["preset", "variant", "seeds", "mix capture", "mix success", "capture - all (paired)", "gap closed"], rows)


UNSEEN = ["g1-6v3", "g2-3v1", "g3-6v2"]


def unseen(d):
    """The preset defaults, M3DDPG, on the scenarios no preset contains, per strategy."""
    rows = []
    for g in UNSEEN:
        runs = d.group("unseen", g, "m3ddpg")
        for s in STRATEGIES:
            cap = rates(runs, s)
            rnd, scr = d.baseline(g, "random", s), d.baseline(g, INTERCEPTOR, s)
            wall = sum(r["wall_s"] for r in runs.values()) / len(runs)
            rows.append([g, s, len(runs), rate_pm(runs, s), pm(rates(runs, s, "success_rate")), f"{rnd:.3f} / {scr:.3f}",
                         f"{(mean_ci(cap)[0] - rnd) / (scr - rnd):.2f}", f"{wall:.0f}"])
    return table(["scenario", "strategy", "seeds", "capture", "success", "random / scripted capture", "gap closed",
                  "wall s"], rows)


def unseen_g4(d):
    g = "g4-8v4"
    # Two runs per seed (every slot, two slots): grouped by their overrides.
    of_g4 = [r for r in d.runs["unseen"] if r["preset"].split("/")[-1] == g]
    every = {r["seed"]: r for r in of_g4 if not r["set"]}
    slots = {r["seed"]: r for r in of_g4 if r["set"] == ["observation.evader_slots=2"]}
    rows = []
    for label, group in (("M3DDPG, every evader slot", every), ("M3DDPG, `evader_slots = 2`", slots)):
        cap = rates(group, "mix")
        rows.append([label, f"{rate_pm(group, 'mix')} ({', '.join(f'{c:.3f}' for c in cap)})", pm(rates(group, "mix", "success_rate")),
                     " / ".join(f"{mean_ci(rates(group, s))[0]:.3f}" for s in ("straight", "curve", "intelligent")),
                     wall_range(group)])
    for policy, label in ((INTERCEPTOR, "scripted interceptor"), ("scripted-exit-aware", "scripted-exit-aware"),
                          ("random", "random")):
        b = {s: d.baseline_row(g, policy, s) for s in STRATEGIES}
        rows.append([label, f"{b['mix']['capture_rate']:.3f}", f"{b['mix']['success_rate']:.3f}",
                     " / ".join(f"{b[s]['capture_rate']:.3f}" for s in ("straight", "curve", "intelligent")), ""])
    return table(["g4 (8v4, 700 m)", "mix capture", "mix success", "straight / curve / intelligent",
                  "wall s (one core, two runs side by side)"], rows)


def best_unseen(d):
    """configs/best/paper-4v2's learner carried over to the unseen scenarios (a scaled-down
    budget, experiments/best-jobs.sh), against the interceptor on the same mix episodes."""
    rows = []
    for g in UNSEEN + ["g4-8v4"]:
        runs = d.group("best-unseen", "unseen-" + g)
        cap = rates(runs, "mix")
        m, h = mean_ci(cap)
        scr = d.baseline(g, INTERCEPTOR, "mix")
        above = "yes" if m - h > scr else ("no (mean above)" if m > scr else "no")
        rows.append([g, f"{m:.3f} ({len(cap)})", f"[{m - h:.3f}, {m + h:.3f}]", f"{scr:.3f}", above, wall_range(runs)])
    return table(["scenario", "learner mix (seeds)", "95 % interval", "interceptor", "interval above it",
                  "wall s per run"], rows)


def clone_unseen(d):
    """The planner's clone (seed 1) beside the planner on each unseen scenario, on the same
    300 episodes per strategy of seed 777 (`pursuit clone`'s own evaluation)."""
    def rate(g, policy, strategy):
        return next(c["stats"]["capture_rate"] for c in d.clone_unseen if c["preset"] == g and c["policy"] == policy
                    and c["stats"]["strategy"] == strategy)
    rows = []
    for g in UNSEEN + ["g4-8v4"]:
        rows.append([g] + [f"{rate(g, 'clone', s):.3f} / {rate(g, 'planner', s):.3f}"
                           for s in ("mix", "straight", "curve", "intelligent")])
    return table(["scenario", "mix: clone / planner", "straight", "curve", "intelligent"], rows)


def speed(d):
    """scripts/bench-speed.sh's ranges (min - max over its repeats), one row per benchmark."""
    machine, rows_by = d.speed[0], {r["row"]: r for r in d.speed[1:]}

    def rate(key):
        r = rows_by[key]
        scaled = lambda x: f"{x / 1e6:.2f}M" if x >= 1e6 else f"{x / 1e3:.0f}k"
        return scaled(r["min"]) if scaled(r["min"]) == scaled(r["max"]) else f"{scaled(r['min'])} - {scaled(r['max'])}"

    def ms(key):
        r = rows_by[key]
        return f"{r['min']:.2f}" if f"{r['min']:.2f}" == f"{r['max']:.2f}" else f"{r['min']:.2f} - {r['max']:.2f}"

    sizes = [k.split()[1] for k in rows_by if k.startswith("scaling ") and k.endswith("agent-steps/s")]
    env = "`pursuit bench env --config configs/paper-4v2.toml --envs 1024 --steps 8000 --threads N`"
    update = "`pursuit bench train --config configs/paper-4v2.toml --updates 300 --threads N --backend both`"
    rows = [
        ["env-steps/s, paper-4v2, B = 1024 (`VecEnv::step_on` a `StepPool`, the default)", env,
         rate("env 1 thread(s) env-steps/s"), rate("env 2 thread(s) env-steps/s")],
        ["the same on rayon (`VecEnv::step`)", "same, `--stepper rayon`", rate("env rayon 1 thread(s) env-steps/s"),
         rate("env rayon 2 thread(s) env-steps/s")],
        [f"agent-steps/s per team size, ~4096 / n envs ({' / '.join(sizes)})",
         "`pursuit bench env --config configs/paper-4v2.toml --scaling --threads 1`",
         " / ".join(rate(f"scaling {z} agent-steps/s") for z in sizes), ""],
        ["per-agent cost against 4v2's, same rows", "same",
         " / ".join(ms(f"scaling {z} per-agent cost vs 4v2") for z in sizes), ""],
        ["ms per M3DDPG update of the default learner (shared actor, twin critics, 4 x 128 rows), native path", update,
         ms("update 1 thread(s) native shared=True critic=own ms"), ms("update 2 thread(s) native shared=True critic=own ms")],
        ["the same update on candle's graph (`--backend candle`)", "same",
         ms("update 1 thread(s) candle shared=True critic=own ms"), ms("update 2 thread(s) candle shared=True critic=own ms")],
        ["ms per update per shape, native (shared/own, shared/global, separate/own, separate/global)",
         "`pursuit bench train --config configs/paper-4v2.toml --updates 200 --threads 1 --all-shapes`",
         " / ".join(ms(f"update shapes native shared={sh} critic={c} ms")
                    for sh, c in (("True", "own"), ("True", "global"), ("False", "own"), ("False", "global"))), ""],
    ]
    header = [f"what ({machine['machine']}, {machine['cores']} cores, {machine['date']}, {machine['repeats']} repeats)",
              "command", "1 thread", "2 threads"]
    return table(header, rows)


def speed_compare(d):
    """The comparisons and whole runs of the speed section, each from its own script's file
    (scripts/bench-numpy.sh, bench-python.sh, bench-torch.sh, bench-avx512.sh, bench-runs.sh)."""
    c = d.speed_compare
    k = lambda x: f"{x / 1e6:.2f}M" if x >= 1e6 else (f"{x / 1e3:.0f}k" if x >= 1e4 else f"{x / 1e3:.1f}k")
    span = lambda lo, hi, f: f(lo) if f(lo) == f(hi) else f"{f(lo)} - {f(hi)}"
    two = lambda x: f"{x:.2f}"
    one = lambda x: f"{x:.1f}x"
    rows = []
    if "numpy" in c:
        n = c["numpy"]
        rows.append(["env-steps/s, paper-4v2, 1024 envs, one thread each, against a numpy batched reference of the same "
                     "game (`crates/sim/bench/numpy_env.py`, which replays the Rust env's trajectories step by step first)",
                     "`scripts/bench-numpy.sh 3`",
                     f"{span(*n['rust_env_steps_per_s'], k)} against {span(*n['numpy_env_steps_per_s'], k)}: "
                     f"{span(*n['rust_over_numpy'], one)}", "", n["date"]])
    if "python" in c:
        p = c["python"]
        r = lambda key, f: span(p[key]["min"], p[key]["max"], f)
        rows.append(["Python `parallel_env` 4v2 against mpe2 `simple_tag_v3` (4 adversaries, 2 good), env-steps/s",
                     "`scripts/bench-python.sh --repeats 5`",
                     f"{r('parallel_env_steps_per_s', k)} against {r('simple_tag_v3_steps_per_s', k)}: "
                     f"{r('parallel_ratio', lambda x: f'{x:.0f}x')}", "", p["date"]])
        rows.append(["Python `vector_env` 4v2, 1024 envs, numpy arrays in and out, env-steps/s", "same",
                     r("vector_env_1024_one_thread_env_steps_per_s", k), "", p["date"]])
    if "torch" in c:
        t = c["torch"]
        rows.append(["ms per update of the default learner in PyTorch (`crates/learn/bench/torch_update.py`), side by "
                     "side with the native and candle paths", "`scripts/bench-torch.sh 3`",
                     f"{span(*t['ms_pytorch'], two)} (native {span(*t['ms_native'], two)}, candle "
                     f"{span(*t['ms_candle'], two)}): native is {span(*t['pytorch_over_native'], one)} faster, candle "
                     f"{span(*t['pytorch_over_candle'], one)}", "", t["date"]])
    if "avx512" in c:
        a = c["avx512"]
        cell = lambda t: (f"{span(*a[f'avx512 {t} thread(s) ms'], two)} (default build beside it: "
                          f"{span(*a[f'default {t} thread(s) ms'], two)})")
        rows.append(["ms per update of the default learner built with `--features avx512` (gemm's AVX-512 kernels, off "
                     "by default), alternated with the default build", "`scripts/bench-avx512.sh 3`", cell(1), cell(2),
                     a["date"]])
    if "runs" in c:
        r = c["runs"]
        for algo, label in (("m3ddpg", "M3DDPG"), ("pso-m3ddpg", "PSO-M3DDPG")):
            rows.append([f"{label}, paper-4v2, 3000 rounds, seed 1, alone on the machine (wall s; env steps)",
                         "`scripts/bench-runs.sh`", "", f"{r[algo]['wall_s']:.0f} s ({r[algo]['env_steps']} env steps)",
                         r["date"]])
    machine = next(iter(c.values()))
    return table([f"what ({machine['machine']}, {machine['cores']} cores)", "command", "1 thread", "2 threads", "measured"],
                 rows)


CEILING_METHODS = (
    ("search-clone", "the search's DAgger clone alone (8 rounds of 400 episodes)"),
    ("search-clone-track", "the same, observation.evader_track on"),
    ("search-clone-mappo", "MAPPO (60 000 episodes) from the search's clone"),
    ("track-anchor-mappo", "MAPPO from the track clone, annealed anchor (2, to 0 over 100 updates)"),
    ("belief-clone-track", "the belief planner's clone alone, observation.evader_track on"),
    ("belief-anchor-mappo", "MAPPO from it, annealed anchor"),
)


def learner_ablation(d):
    """Issue 30's learner: every method tried to end above the planner (experiments/
    ceiling-jobs.sh, data runs/ceiling.jsonl) beside configs/best's (the planner's clone, then
    MAPPO; runs/best.jsonl) and the planner and search on the same episodes."""
    rows = []
    for p in PRESETS:
        planner_mix = d.baseline(p, "planner", "mix")
        methods = [("configs/best: MAPPO from the planner's clone (shipped)", d.group("best", p))]
        for name, label in CEILING_METHODS:
            # d.group keys by seed, and every method here has seed 1: filter the runs by name.
            runs = {r["seed"]: r for r in d.runs["ceiling"] if r["run"].rsplit("-s", 1)[0] == f"{p}-{name}"}
            if runs:
                methods.append((label, runs))
        for label, runs in methods:
            mix = rates(runs, "mix")
            m, h = mean_ci(mix)
            last = [evaluation(r, "mix", suffix="-last")["capture_rate"]
                    for _, r in sorted(runs.items()) if has_evaluation(r, "-last")]
            rows.append([p, label, len(mix), rate_pm(runs, "mix") if len(mix) > 1 or _shares(runs, "mix") else f"{m:.3f}",
                         " / ".join(f"{sum(rates(runs, s)) / len(mix):.3f}" for s in ("straight", "curve", "intelligent")),
                         f"{m - planner_mix:+.3f}", f"{sum(last) / len(last):.3f}" if last else "",
                         wall_range(runs)])
        rows.append([p, "planner / belief planner / search (the teachers)", "",
                     f"{planner_mix:.3f} / {d.baseline(p, 'belief-planner', 'mix'):.3f} / {d.baseline(p, 'search', 'mix'):.3f}",
                     " / ".join(f"{d.baseline(p, 'planner', s):.3f}" for s in ("straight", "curve", "intelligent")),
                     "", "", ""])
    return table(["preset", "method", "seeds", "mix", "straight / curve / intelligent", "mix - planner",
                  "mix, last checkpoint", "wall s"], rows)


TABLES = {
    "headline": headline,
    "presets": presets,
    "bound": bound,
    "bound-samples": bound_samples,
    "planner": planner,
    "allocation-rules": allocation_rules,
    "interceptor-outcomes": interceptor_outcomes,
    **{f"ceiling-{g}": (lambda d, g=g: ceiling(d, g)) for g in PRESETS + UNSEEN + ["g4-8v4"]},
    "learner-ablation": learner_ablation,
    "clone-unseen": clone_unseen,
    "speed": speed,
    "speed-compare": speed_compare,
    "ten-seeds": ten_seeds,
    "pso-vs-m3ddpg": pso_vs_m3ddpg,
    "best": best,
    "best-bars": best_bars,
    "time-to-skill": time_to_skill,
    "clone": clone,
    "ablation": ablation,
    "unseen": unseen,
    "unseen-g4": unseen_g4,
    "best-unseen": best_unseen,
    **swarm_tables.TABLES,
    **robust_tables.TABLES,
}


def table_numbers(rendered):
    """The rates a table states on its own: every three-decimal number that is not an
    interval's half-width (after ±) or a signed difference."""
    return {m.group(0) for m in RATE.finditer(rendered)
            if not re.search(r"(±\s*|[+-])$", rendered[max(0, m.start() - 3):m.start()])}


def render_document(text, data, where):
    """The document with every table rendered again, and the problems found: unknown or
    unclosed markers, and prose (not table rows) of a table's own section (its `##` heading)
    that repeats one of the table's rates."""
    out, problems = [], []
    sections = [[]]  # per section: its prose lines, then the rates of its rendered tables
    numbers = [{}]
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        m = START.match(line)
        if not m:
            if line.startswith("## "):
                sections.append([])
                numbers.append({})
            elif not line.startswith("|"):
                sections[-1].append((i + 1, line))
            out.append(line)
            i += 1
            continue
        name = m.group(1)
        try:
            end = lines.index(END, i + 1)
        except ValueError:
            problems.append(f"{where}:{i + 1}: table {name} has no `{END}` line")
            return text, problems
        if name not in TABLES:
            problems.append(f"{where}:{i + 1}: no table called {name} (known: {', '.join(TABLES)})")
            out.extend(lines[i:end + 1])
        else:
            _seeds_read.clear()
            with provenance.reading() as touched:
                rendered = TABLES[name](data)
            note, unclean = provenance.footnote(touched)
            if LEGACY_SEED in _seeds_read:
                legacy = (f"<sub>**Development-seed episodes** (seed {LEGACY_SEED}, which choices also read): made "
                          "before the seeds' roles were set apart (issue 42); "
                          f"`experiments/results-runs.sh` remakes them on the report seed {EVAL_SEED}.</sub>")
                note = legacy if note is None else note + " " + legacy
            problems += [f"{where}:{i + 1}: table {name}: {p}" for p in unclean]
            if note:
                rendered += "\n\n" + note
            for number in table_numbers(rendered):
                numbers[-1].setdefault(number, name)
            out.extend([line, rendered, END])
        i = end + 1
    for prose, own in zip(sections, numbers):
        for lineno, line in prose:
            for number in RATE.findall(line):
                if number in own:
                    problems.append(f"{where}:{lineno}: the prose repeats {number} of table {own[number]}; "
                                    "cite the table")
    return "\n".join(out), problems


# The dated log: its numbers are the record of their day, typed as they were measured.
LOG = "docs/experiments.md"


def prose_lines(text):
    """(line number, line) of every line outside the rendered tables' markers."""
    inside = False
    for k, line in enumerate(text.split("\n"), 1):
        if START.match(line):
            inside = True
        elif line == END:
            inside = False
        elif not inside:
            yield k, line


def untabled_numbers(root, data):
    """Every three-decimal number in the prose of README.md and docs/*.md (the dated log
    aside) that no rendered table holds: a number typed by hand, which could drift from
    the data. Such a number cites a table, or moves to the dated log."""
    docs = ["README.md"] + sorted(os.path.join("docs", f) for f in os.listdir(os.path.join(root, "docs"))
                                  if f.endswith(".md"))
    rendered = set()
    texts = {}
    for doc in docs:
        with open(os.path.join(root, doc)) as f:
            texts[doc] = f.read()
        inside = False
        for line in texts[doc].split("\n"):
            if START.match(line):
                inside = True
            elif line == END:
                inside = False
            elif inside:
                rendered.update(RATE.findall(line))
    problems = []
    for doc in docs:
        if doc == LOG:
            continue
        for k, line in prose_lines(texts[doc]):
            for number in RATE.findall(line):
                if number not in rendered:
                    problems.append(f"{doc}:{k}: {number} is typed in prose and no rendered table holds it; "
                                    f"cite a table, or move the measurement to {LOG}")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="fail when a table and its data disagree")
    ap.add_argument("--root", default=ROOT, help="the repository (default: this one)")
    args = ap.parse_args()
    data = Data(os.path.join(args.root, "docs", "results", "data"))
    failures = []
    for doc in DOCUMENTS:
        path = os.path.join(args.root, doc)
        with open(path) as f:
            text = f.read()
        rendered, problems = render_document(text, data, doc)
        failures += problems
        if rendered != text:
            if args.check:
                failures.append(f"{doc}: a table differs from what docs/results/data renders; "
                                "run experiments/results_tables.py")
            else:
                with open(path, "w") as f:
                    f.write(rendered)
    failures += untabled_numbers(args.root, data)
    for f in failures:
        print(f, file=sys.stderr)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
