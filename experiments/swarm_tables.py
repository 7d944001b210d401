"""The swarm tables of docs/results.md ("Swarms", issue 31), rendered by results_tables.py
from the files experiments/swarm.sh and scripts/bench-python.sh --swarm write:

    swarm-bench      swarm-bench.jsonl: per-agent step cost from 4v2 to 1024v512
    swarm-baselines  swarm-baselines.jsonl: random, the interceptor (local and exact
                     reallocation) and the planner on every swarm preset
    swarm-transfer   swarm-transfer.jsonl: the 16v8 learner flown on every size, and the
                     learner trained at 64v32 directly, beside the interceptor
    swarm-python     swarm-python.jsonl: parallel_env and vector_env agent-steps/s
    ray-cluster      ray-cluster.jsonl (scripts/bench-ray-cluster.sh): the RLlib example on
                     one node and on two
"""
import json
import os
import statistics

import provenance

from stats import markdown_table as _table, mean_ci

SIZES = ["4v2", "16v8", "64v32", "256v128", "1024v512"]
PRESETS = ["swarm-16v8", "swarm-64v32", "swarm-256v128"]


def load(root):
    """Each swarm data file's lines, or [] where no step has written it yet."""
    files = {}
    for key in ("bench", "baselines", "transfer", "python", "ray", "search"):
        name = "ray-cluster.jsonl" if key == "ray" else f"swarm-{key}.jsonl"
        path = os.path.join(root, name)
        files[key] = provenance.load_jsonl(path) if os.path.isfile(path) else []
    return files


def _rate(x):
    return f"{x / 1e6:.2f}M" if x >= 1e6 else f"{x / 1e3:.0f}k"


def bench(d):
    machine, lines = d.swarm["bench"][0], d.swarm["bench"][1:]
    rows = []
    for size in SIZES:
        got = [l for l in lines if l["size"] == size]
        if not got:
            continue
        rate = [l["agent_steps_per_s"] for l in got]
        cost = [l["per_agent_cost_vs_first"] for l in got]
        rows.append([size, f"{got[0]['field']:.0f} m", got[0]["envs"], f"{_rate(min(rate))} - {_rate(max(rate))}",
                     f"{statistics.median(cost):.2f}x ({min(cost):.2f} - {max(cost):.2f})"])
    header = ["n vs m", "field", "envs", "agent-steps/s, one thread",
              f"per-agent cost vs 4v2, median (range) of {len(lines) // max(len(rows), 1)}"]
    note = (f"\n\n({machine['machine']}, {machine['cores']} cores, {machine['date']}; `experiments/swarm.sh bench`: "
            "`pursuit bench env --config configs/swarm-16v8.toml --scaling --keep-density --sizes "
            "4v2,16v8,64v32,256v128,1024v512 --threads 1`, the sizes side by side in each run.)")
    return _table(header, rows) + note


def _baseline(d, preset, policy, reallocation="local"):
    return next(l for l in d.swarm["baselines"]
                if (l["preset"], l["policy"], l["reallocation"]) == (preset, policy, reallocation))


def _steps_to_half(l):
    return "-" if l["mean_steps_to_half"] is None else f"{l['mean_steps_to_half']:.0f} ({l['half_caught_rate']:.2f})"


def baselines(d):
    names = {"random": "random", "scripted": "interceptor", "planner": "planner"}
    rows = []
    for preset in PRESETS:
        for policy, reallocation in (("random", "local"), ("scripted", "local"), ("scripted", "exact"),
                                     ("planner", "local")):
            l = _baseline(d, preset, policy, reallocation)
            ms = 1000 * l["wall_s"] / (l["episodes"] * l["mean_steps"])
            label = names[policy] + (" (exact reallocation)" if reallocation == "exact" else "")
            rows.append([preset, label, l["episodes"], f"{l['capture_rate']:.3f}", f"{l['escape_rate']:.3f}",
                         _steps_to_half(l), f"{l['mean_steps']:.0f}", f"{ms:.2f}"])
    header = ["preset", "policy", "episodes", "captured", "escaped", "steps to half (share reaching it)",
              "mean steps", "ms per step (env and policy, one core)"]
    return _table(header, rows)


def transfer(d):
    rows = []
    for kind, trained in (("transfer", "swarm-16v8"), ("direct", "swarm-64v32")):
        runs = [l for l in d.swarm["transfer"] if l["kind"] == kind]
        for preset in PRESETS:
            got = sorted((l for l in runs if l["preset"] == preset), key=lambda l: l["seed"])
            if not got:
                continue
            captured = [l["capture_rate"] for l in got]
            m, h = mean_ci(captured)
            interceptor = _baseline(d, preset, "scripted")["capture_rate"]
            random = next((l["capture_rate"] for l in d.swarm["baselines"]
                           if (l["preset"], l["policy"]) == (preset, "random")), None)
            worst = min(captured) - interceptor
            walls = [l["train_wall_s"] for l in got]
            rows.append([trained, preset, len(got), f"{m:.3f} ± {h:.3f}" if len(got) > 1 else f"{m:.3f}",
                         " / ".join(f"{c:.3f}" for c in captured), "-" if random is None else f"{random:.3f}",
                         f"{interceptor:.3f}", f"{worst:+.3f}",
                         f"{statistics.mean(l['escape_rate'] for l in got):.3f}",
                         f"{min(walls):.0f} - {max(walls):.0f}"])
    header = ["trained on", "flown on", "seeds", "captured", "per seed", "random", "interceptor",
              "worst seed - interceptor",
              "escaped", "training wall s"]
    return _table(header, rows)


def python(d):
    machine, lines = d.swarm["python"][0], d.swarm["python"][1:]
    span = lambda r: f"{_rate(r['median'])} ({_rate(r['min'])} - {_rate(r['max'])})"
    rows = [[l["preset"], l["pursuers"], l["obs_dim"], span(l["parallel_agent_steps_per_s"]), l["vector_envs"],
             span(l["vector_agent_steps_per_s"])] for l in lines]
    header = ["preset", "pursuers (rows per step)", "observation", "`parallel_env` agent-steps/s, median (range)",
              "`vector_env` envs", "`vector_env` agent-steps/s, one thread, median (range)"]
    note = (f"\n\n({machine['machine']}, {machine['cores']} cores, {machine['date']}, {lines[0]['repeats']} repeats; "
            "`scripts/bench-python.sh --swarm`.)")
    return _table(header, rows) + note


def ray_cluster(d):
    machine, lines = d.swarm["ray"][0], d.swarm["ray"][1:]
    one = next(l for l in lines if l["nodes"] == 1)["env_steps_per_s"]
    rows = [[l["nodes"], l["env_runners"], l["runner_nodes"], f"{l['env_steps_per_s']:.0f}", f"{l['env_steps_per_s'] / one:.2f}x",
             f"{l['sample_seconds']:.2f}", f"{l['learn_seconds']:.2f}"] for l in lines]
    header = ["nodes", "EnvRunners", "nodes that sampled", "env steps/s, whole iteration (median)", "against one node",
              "sampling s per iteration", "learner s per iteration"]
    note = (f"\n\n({machine['machine']}, {machine['cores']} cores, {machine['date']}; paper-4v2, 2000 env steps per "
            f"iteration, 4 envs per runner, the median of {lines[0]['iterations']} iterations after the first.)")
    return _table(header, rows) + note


def search(d):
    """The search at swarm size beside the planner and the belief planner on the same
    episodes (experiments/swarm-search.sh): capture with its episodes' interval, the paired
    difference to the planner, and the time per step against the planner's."""
    import stats

    rows_of = {(r["preset"], r["policy"]): r for r in d.swarm["search"]}
    rows = []
    for preset in PRESETS:
        planner = rows_of.get((preset, "planner"))
        if planner is None:
            continue
        for policy in ("planner", "belief-planner", "search"):
            r = rows_of[(preset, policy)]
            m, lo, hi = stats.episodes(stats.shares(r))
            if policy == "planner":
                diff = "-"
            else:
                dm, dlo, dhi = stats.paired(stats.shares(r), stats.shares(planner))
                diff = f"{dm:+.3f} ± {(dhi - dlo) / 2:.3f}"
            rows.append([preset, policy, r["episodes"], f"{m:.3f} ± {(hi - lo) / 2:.3f}", diff,
                         f"{r['escape_rate']:.3f}", f"{r['ms_per_step']:.1f}",
                         f"{r['ms_per_step'] / planner['ms_per_step']:.1f}x"])
    return _table(["preset", "policy", "episodes", "mix capture", "against the planner (paired)", "escaped",
                   "ms per step, one thread", "time against the planner"], rows)


def _measured(render, key, command):
    """`render`, or a line naming the command when its data file is not written yet."""
    return lambda d: render(d) if d.swarm[key] else f"(not measured yet: `{command}`)"


TABLES = {
    "ray-cluster": _measured(ray_cluster, "ray", "scripts/bench-ray-cluster.sh"),
    "swarm-bench": _measured(bench, "bench", "experiments/swarm.sh bench"),
    "swarm-baselines": _measured(baselines, "baselines", "experiments/swarm.sh baselines"),
    "swarm-transfer": _measured(transfer, "transfer", "experiments/swarm.sh transfer"),
    "swarm-python": _measured(python, "python", "scripts/bench-python.sh --swarm"),
    "swarm-search": _measured(search, "search", "experiments/swarm-search.sh"),
}
