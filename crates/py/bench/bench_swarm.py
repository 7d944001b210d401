"""The Python package at swarm scale: agent-steps per second (one row per pursuer, the
fixed-size observation) of ``parallel_env`` and ``vector_env`` on the swarm presets, side
by side in one process with paper-4v2 as the reference, under pre-sampled uniform random
actions. ``vector_env`` steps about 4096 pursuers per call (4096 / n envs) on one thread.

Each measurement is repeated; one JSON line per preset gives the median and range (min-max)
over the repeats. Run: ``scripts/bench-python.sh --swarm`` (it makes the virtual
environment and writes docs/results/data/swarm-python.jsonl), or
``python crates/py/bench/bench_swarm.py --repeats 3`` inside one that has pursuit.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import pursuit

REPO = pathlib.Path(__file__).resolve().parents[3]
PRESETS = ["paper-4v2", "swarm-16v8", "swarm-64v32", "swarm-256v128"]


def parallel_agent_rate(config: str, agent_steps: int, seed: int) -> float:
    """Pursuer rows per second through the PettingZoo dicts, resetting when an episode ends."""
    env = pursuit.parallel_env(config=config)
    env.reset(seed=seed)
    n = len(env.possible_agents)
    steps = max(agent_steps // n, 20)
    pool = np.random.default_rng(seed).uniform(-1, 1, (64, n, 2)).astype(np.float32)
    start = time.perf_counter()
    for t in range(steps):
        if not env.agents:
            env.reset()
        row = pool[t % 64]
        env.step({a: row[k] for k, a in enumerate(env.agents)})
    return steps * n / (time.perf_counter() - start)


def vector_agent_rate(config: str, agent_steps: int, seed: int) -> tuple[float, int]:
    """Pursuer rows per second of one ``vector_env`` of about 4096 pursuers, numpy included."""
    probe = pursuit.parallel_env(config=config)
    n = len(probe.possible_agents)
    num_envs = max(4096 // n, 1)
    vec = pursuit.vector_env(config=config, num_envs=num_envs, threads=1)
    vec.reset(seed=seed)
    pool = [np.random.default_rng(seed + k).uniform(-1, 1, (num_envs, n, 2)).astype(np.float32) for k in range(8)]
    steps = max(agent_steps // (num_envs * n), 10)
    start = time.perf_counter()
    for t in range(steps):
        vec.step(pool[t % 8])
    return steps * num_envs * n / (time.perf_counter() - start), num_envs


def spread(values):
    return {"median": float(np.median(values)), "min": min(values), "max": max(values)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--parallel-agent-steps", type=int, default=200_000)
    parser.add_argument("--vector-agent-steps", type=int, default=4_000_000)
    args = parser.parse_args()
    rates = {p: {"parallel": [], "vector": []} for p in PRESETS}
    envs = {}
    for r in range(args.repeats):
        # Presets alternate within a repeat, so that a noisy machine hits them alike.
        for preset in PRESETS:
            config = str(REPO / "configs" / f"{preset}.toml")
            rates[preset]["parallel"].append(parallel_agent_rate(config, args.parallel_agent_steps, r))
            rate, envs[preset] = vector_agent_rate(config, args.vector_agent_steps, r)
            rates[preset]["vector"].append(rate)
    for preset in PRESETS:
        env = pursuit.parallel_env(config=str(REPO / "configs" / f"{preset}.toml"))
        agent = env.possible_agents[0]
        print(json.dumps({
            "preset": preset,
            "pursuers": len(env.possible_agents),
            "obs_dim": int(env.observation_space(agent).shape[0]),
            "vector_envs": envs[preset],
            "repeats": args.repeats,
            "parallel_agent_steps_per_s": spread(rates[preset]["parallel"]),
            "vector_agent_steps_per_s": spread(rates[preset]["vector"]),
        }))


if __name__ == "__main__":
    main()
