"""Stable-Baselines3's PPO on the pursuers, through SuperSuit, as PettingZoo's tutorials do it.

The ParallelEnv becomes a vector env with one slot per pursuer
(``pettingzoo_env_to_vec_env_v1``), copies of it are stacked (``concat_vec_envs_v1``), and
one PPO policy is shared by every pursuer (parameter sharing). After training, the policy
flies the pursuers on fresh episodes (``pursuit.evaluate``, the toolkit's one evaluation, on a
seed that training never used) beside the random and scripted baselines on the same episodes.

    pip install "crates/py[sb3]"
    python crates/py/examples/sb3_ppo.py --config configs/paper-4v2.toml --steps 100000

prints one JSON line per policy and, with ``--save``, writes the model (``PPO.load`` reads it
back). ``--two-sided`` plays the two-sided game (``evaders.policy = "learned"``, docs/model.md
§9) with both teams on the one shared network, as SuperSuit does for unlike agents: the
evaders' observations are padded to the pursuers' length (``pad_observations_v0``) and every
observation gets its team as a one-hot (``agent_indicator_v0(type_only=True)``); each agent
still learns from its own reward, so the two teams play against each other. The evaluation
then plays the trained pursuers against the trained evaders and against random evaders. Measured on a 2-core laptop-class CPU, paper-4v2, seed 1: 100k pursuer steps train in
about 16 s and reach mix capture 0.37 on 200 episodes (random 0.10, scripted 0.385).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import supersuit
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecMonitor

import pursuit

#: The evaluation seed of ``pursuit eval`` and the project's results tables.
EVAL_SEED = 1_000_000


def make_parallel_env(config: str | None, two_sided: bool = False):
    """The scenario's ParallelEnv; two-sided, with learned evaders and the padding and team
    indicator that let one network serve both teams."""
    if not two_sided:
        return pursuit.parallel_env(config)
    env = pursuit.parallel_env(config, evaders_policy="learned")
    return supersuit.agent_indicator_v0(supersuit.pad_observations_v0(env), type_only=True)


def make_vec_env(config: str | None, envs: int, seed: int, two_sided: bool = False):
    """``envs`` copies of the scenario as one SB3 vector env with a slot per agent."""
    markov = supersuit.pettingzoo_env_to_vec_env_v1(make_parallel_env(config, two_sided))
    stacked = supersuit.concat_vec_envs_v1(markov, envs, num_cpus=0, base_class="stable_baselines3")
    # SuperSuit's SB3 wrapper has no seed(); SB3 would call it, so PPO gets no seed and the
    # envs are seeded here instead (copy i plays episodes of seed + i, then its derived ones).
    stacked.venv.reset(seed=seed)
    return VecMonitor(stacked)


def train(config: str | None, steps: int, envs: int, seed: int, two_sided: bool = False) -> PPO:
    set_random_seed(seed)
    model = PPO(
        "MlpPolicy",
        make_vec_env(config, envs, seed, two_sided),
        n_steps=256,
        batch_size=512,
        learning_rate=3e-4,
        device="cpu",
        verbose=0,
    )
    model.learn(total_timesteps=steps)
    return model


def evaluate(model: PPO, config: str | None, strategy: str, episodes: int, seed: int) -> dict:
    """The trained policy (deterministic actions) and both baselines on the same episodes."""

    def act(obs: np.ndarray) -> np.ndarray:
        return model.predict(obs, deterministic=True)[0]

    return {
        name: pursuit.evaluate(policy, config, strategy, episodes, seed)
        for name, policy in (("ppo", act), ("random", "random"), ("scripted", "scripted"))
    }


def evaluate_two_sided(model: PPO, config: str | None, episodes: int, seed: int) -> dict:
    """The trained pursuers against the trained evaders and against random ones."""
    rng = np.random.default_rng(seed)

    def act(obs: np.ndarray) -> np.ndarray:
        return model.predict(obs, deterministic=True)[0]

    def random_evaders(obs: np.ndarray) -> np.ndarray:
        return rng.uniform(-1, 1, (len(obs), 2)).astype(np.float32)

    env = make_parallel_env(config, two_sided=True)
    return {
        name: pursuit.evaluate_duel(env, act, evaders, episodes, seed)
        for name, evaders in (("ppo-vs-ppo", act), ("ppo-vs-random", random_evaders))
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="preset TOML (default: the paper's 4-vs-2 scenario)")
    parser.add_argument("--steps", type=int, default=100_000, help="pursuer steps to train on")
    parser.add_argument("--envs", type=int, default=8, help="copies of the scenario stepped together")
    parser.add_argument("--seed", type=int, default=1, help="training seed (networks and episodes)")
    parser.add_argument("--strategy", default="mix", choices=["straight", "curve", "intelligent", "mix", "all"])
    parser.add_argument("--eval-episodes", type=int, default=200)
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    parser.add_argument("--save", default=None, help="write the trained model here (a .zip)")
    parser.add_argument("--two-sided", action="store_true", help="learned evaders: both teams on one network")
    args = parser.parse_args(argv)
    for name in ("steps", "envs", "eval_episodes"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} {getattr(args, name)}: expected at least 1")
    if args.seed == args.eval_seed:
        parser.error(f"--seed {args.seed} equals --eval-seed: evaluate on episodes training never saw")
    # One thread: PPO's small networks gain nothing from more, and parallel seeds stay fair.
    torch.set_num_threads(1)
    model = train(args.config, args.steps, args.envs, args.seed, args.two_sided)
    if args.save:
        model.save(args.save)
    if args.two_sided:
        results = evaluate_two_sided(model, args.config, args.eval_episodes, args.eval_seed)
    else:
        results = evaluate(model, args.config, args.strategy, args.eval_episodes, args.eval_seed)
    for name, stats in results.items():
        print(json.dumps({"policy": name, **stats} if isinstance(stats, dict) else {"policy": name, "strategies": stats}))
    return results


if __name__ == "__main__":
    main(sys.argv[1:])
