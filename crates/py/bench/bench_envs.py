"""Env-steps per second of the Python package, side by side in one process:

* ``parallel_env`` 4v2 (paper-4v2) against mpe2's ``simple_tag_v3`` parallel env with 4
  adversaries and 2 good agents (continuous actions), both stepped with pre-sampled uniform
  random actions through their PettingZoo dicts, resetting when an episode ends;
* ``vector_env`` 4v2 with 1024 envs on one thread, actions and results as numpy arrays.

Each measurement is repeated and printed as a range (min-max) over the repeats.
Run: ``scripts/bench-python.sh`` (it makes the virtual environment), or
``python crates/py/bench/bench_envs.py --repeats 5`` inside one that has pursuit and mpe2.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import pursuit

REPO = pathlib.Path(__file__).resolve().parents[3]


def parallel_rate(env, steps: int, seed: int) -> float:
    """Env-steps per second of a PettingZoo ParallelEnv under random actions."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    agents = list(env.agents)
    shape = env.action_space(agents[0]).shape
    low, high = env.action_space(agents[0]).low, env.action_space(agents[0]).high
    pool = rng.uniform(low, high, (1024, len(env.possible_agents)) + shape).astype(np.float32)
    start = time.perf_counter()
    for t in range(steps):
        if not env.agents:
            env.reset()
        row = pool[t % 1024]
        env.step({a: row[k] for k, a in enumerate(env.agents)})
    return steps / (time.perf_counter() - start)


def vector_rate(num_envs: int, steps: int, threads: int, config: str) -> float:
    vec = pursuit.vector_env(config=config, num_envs=num_envs, threads=threads)
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    pool = [rng.uniform(-1, 1, (num_envs, vec.num_agents, 2)).astype(np.float32) for _ in range(8)]
    start = time.perf_counter()
    for t in range(steps):
        vec.step(pool[t % 8])
    return num_envs * steps / (time.perf_counter() - start)


def spread(values):
    return {"min": min(values), "max": max(values), "median": float(np.median(values))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--parallel-steps", type=int, default=20000)
    parser.add_argument("--mpe-steps", type=int, default=2000)
    parser.add_argument("--vector-steps", type=int, default=300)
    parser.add_argument("--num-envs", type=int, default=1024)
    args = parser.parse_args()
    config = str(REPO / "configs" / "paper-4v2.toml")

    from mpe2 import simple_tag_v3

    ours, mpe, ratios, vector = [], [], [], []
    for r in range(args.repeats):
        a = parallel_rate(pursuit.parallel_env(config=config), args.parallel_steps, seed=r)
        b = parallel_rate(
            simple_tag_v3.parallel_env(num_good=2, num_adversaries=4, num_obstacles=2, max_cycles=300, continuous_actions=True),
            args.mpe_steps,
            seed=r,
        )
        ours.append(a)
        mpe.append(b)
        ratios.append(a / b)
        vector.append(vector_rate(args.num_envs, args.vector_steps, 1, config))
        print(f"repeat {r}: parallel_env {a:,.0f}/s, simple_tag_v3 {b:,.0f}/s, ratio {a / b:.1f}x; vector_env {vector[-1]:,.0f} env-steps/s", flush=True)
    print(
        json.dumps(
            {
                "parallel_env_steps_per_s": spread(ours),
                "simple_tag_v3_steps_per_s": spread(mpe),
                "parallel_ratio": spread(ratios),
                "vector_env_1024_one_thread_env_steps_per_s": spread(vector),
            }
        )
    )


if __name__ == "__main__":
    main()
