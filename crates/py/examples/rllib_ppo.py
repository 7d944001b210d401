"""RLlib's PPO on the pursuers: one policy shared by every pursuer, RLlib's current API stack
(RLModule, Learner, EnvRunner), the ParallelEnv through RLlib's PettingZoo wrapper.

Local by default (a Ray instance started for the run); ``--address`` joins a running cluster
(``auto`` on a cluster machine, ``ray://HEAD:10001`` from outside) and ``--workers`` sets how
many EnvRunner actors sample in parallel (0 samples in the driver). Each training iteration
prints one JSON line with RLlib's episode metrics (mean return and length of the episodes it
finished) and the sampling throughput; at the end the policy's mean action flies the pursuers
on fresh episodes (``pursuit.evaluate``, a seed that training never used) beside the random
and scripted baselines.

    pip install "crates/py[rllib]"
    python crates/py/examples/rllib_ppo.py --config configs/paper-4v2.toml --iterations 20
    python crates/py/examples/rllib_ppo.py --address auto --workers 16 --iterations 200

``--two-sided`` plays the two-sided game (``evaders.policy = "learned"``, docs/model.md §9)
and trains both teams at once, one policy per team (``pursuers`` and ``evaders``, RLlib's
multi-agent policy mapping); the evaluation then plays the trained pursuers against the
trained evaders and against random evaders on fresh episodes.

docs/python.md says how this scales and what it measured.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import ray  # noqa: E402
import torch  # noqa: E402
from ray.rllib.algorithms.ppo import PPOConfig  # noqa: E402
from ray.rllib.core.columns import Columns  # noqa: E402
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv  # noqa: E402
from ray.tune.registry import register_env  # noqa: E402

import pursuit  # noqa: E402

#: The evaluation seed of ``pursuit eval`` and the project's results tables.
EVAL_SEED = 1_000_000
#: The policy every pursuer maps to, and (two-sided) the one every evader maps to.
POLICY = "pursuers"
EVADER_POLICY = "evaders"


def make_env(env_config: dict) -> ParallelPettingZooEnv:
    return ParallelPettingZooEnv(pursuit.parallel_env(env_config.get("config"), overrides=env_config.get("overrides")))


def team_of(agent_id: str, *_, **__) -> str:
    """RLlib's policy mapping: one policy per team."""
    return EVADER_POLICY if agent_id.startswith("evader_") else POLICY


def env_overrides(args: argparse.Namespace) -> dict:
    return {"evaders.policy": "learned"} if args.two_sided else {}


def build(args: argparse.Namespace):
    register_env("pursuit", make_env)
    policies = {POLICY, EVADER_POLICY} if args.two_sided else {POLICY}
    config = (
        PPOConfig()
        .environment("pursuit", env_config={"config": args.config, "overrides": env_overrides(args)})
        .multi_agent(policies=policies, policy_mapping_fn=team_of)
        .env_runners(num_env_runners=args.workers, num_envs_per_env_runner=args.envs_per_worker)
        .training(
            train_batch_size_per_learner=args.batch,
            minibatch_size=min(512, args.batch),
            num_epochs=4,
            lr=3e-4,
        )
        .debugging(seed=args.seed)
    )
    return config.build_algo()


def _plain(value):
    """RLlib's metrics may be numpy scalars; JSON wants Python numbers."""
    return value.item() if isinstance(value, np.generic) else value


def iteration_line(index: int, result: dict, seconds: float) -> dict:
    runners, timers = result.get("env_runners", {}), result.get("timers", {})
    sampled = _plain(runners.get("num_env_steps_sampled", 0))
    line = {
        "iteration": index,
        "episode_return_mean": runners.get("episode_return_mean"),
        "episode_len_mean": runners.get("episode_len_mean"),
        # Per policy: with --two-sided, each team's mean episode return.
        "policy_returns_mean": {k: _plain(v) for k, v in runners.get("module_episode_returns_mean", {}).items()},
        "episodes": runners.get("num_episodes"),
        "env_steps": sampled,
        "env_steps_lifetime": result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime")),
        "seconds": round(seconds, 3),
        "sample_seconds": round(timers.get("env_runner_sampling_timer", float("nan")), 3),
        "learn_seconds": round(timers.get("learner_update_timer", float("nan")), 3),
        "env_steps_per_s": round(sampled / seconds, 1) if seconds > 0 else None,
    }
    return {key: _plain(value) for key, value in line.items()}


def policy_of(algo, policy: str = POLICY):
    """The trained module's mean action (the Gaussian's first half), for pursuit.evaluate."""
    module = algo.get_module(policy)

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module.forward_inference({Columns.OBS: torch.from_numpy(obs)})
        mean = out[Columns.ACTION_DIST_INPUTS][:, :2].numpy()
        return np.clip(mean, -1.0, 1.0)

    return act


def runner_sampling(algo) -> list[dict]:
    """Each remote EnvRunner's Ray node and the env steps its process took: on a cluster,
    which machines sampled."""

    def where(_runner):
        import pursuit.parallel

        return {"node": ray.get_runtime_context().get_node_id(), "env_steps": pursuit.parallel.steps_in_process()}

    if algo.env_runner_group is None or algo.env_runner_group.num_remote_env_runners() == 0:
        return []
    return algo.env_runner_group.foreach_env_runner(where, local_env_runner=False)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="preset TOML (default: the paper's 4-vs-2 scenario)")
    parser.add_argument("--iterations", type=int, default=20, help="training iterations (each one batch)")
    parser.add_argument("--batch", type=int, default=4000, help="env steps per training iteration")
    parser.add_argument("--workers", type=int, default=1, help="EnvRunner actors (0: sample in the driver)")
    parser.add_argument("--envs-per-worker", type=int, default=4)
    parser.add_argument("--address", default=None, help="a running Ray cluster (default: start one here)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--two-sided", action="store_true", help="learned evaders: train both teams, one policy each")
    parser.add_argument("--strategy", default="mix", choices=["straight", "curve", "intelligent", "mix", "all"])
    parser.add_argument("--eval-episodes", type=int, default=200)
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    args = parser.parse_args(argv)
    for name in ("iterations", "batch", "envs_per_worker", "eval_episodes"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} {getattr(args, name)}: expected at least 1")
    if args.workers < 0:
        parser.error(f"--workers {args.workers}: expected 0 or more")
    if args.seed == args.eval_seed:
        parser.error(f"--seed {args.seed} equals --eval-seed: evaluate on episodes training never saw")
    if args.config is not None:
        # Every EnvRunner opens the preset itself: give it a path that holds on each machine.
        args.config = os.path.abspath(args.config)
        pursuit.parallel_env(args.config)  # a bad preset fails here, before Ray starts
    ray.init(address=args.address, include_dashboard=False, log_to_driver=False)
    try:
        algo = build(args)
        for index in range(1, args.iterations + 1):
            start = time.perf_counter()
            result = algo.train()
            print(json.dumps(iteration_line(index, result, time.perf_counter() - start)), flush=True)
        print(json.dumps({"env_runners": runner_sampling(algo)}), flush=True)
        act = policy_of(algo)
        if args.two_sided:
            rng = np.random.default_rng(args.eval_seed)

            def random_evaders(obs: np.ndarray) -> np.ndarray:
                return rng.uniform(-1, 1, (len(obs), 2)).astype(np.float32)

            duel = pursuit.parallel_env(args.config, overrides=env_overrides(args))
            results = {
                name: pursuit.evaluate_duel(duel, act, evaders, args.eval_episodes, args.eval_seed)
                for name, evaders in (("ppo-vs-ppo", policy_of(algo, EVADER_POLICY)), ("ppo-vs-random", random_evaders))
            }
        else:
            results = {
                name: pursuit.evaluate(policy, args.config, args.strategy, args.eval_episodes, args.eval_seed)
                for name, policy in (("ppo", act), ("random", "random"), ("scripted", "scripted"))
            }
        for name, stats in results.items():
            print(json.dumps({"policy": name, **stats} if isinstance(stats, dict) else {"policy": name, "strategies": stats}))
        algo.stop()
    finally:
        ray.shutdown()
    return results


if __name__ == "__main__":
    main(sys.argv[1:])
