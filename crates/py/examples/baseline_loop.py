"""From `pip install` to a number: two hand-written policies on the ParallelEnv, with an
episode summary for each.

* ``random`` -- uniform actions in [-1, 1]^2;
* ``chase``  -- read from the egocentric observation: full throttle, turn toward the bearing
  of the pursuer's own evader (its first evader slot), and turn back toward the field when a
  wall is closer than one tenth of the field.

    python crates/py/examples/baseline_loop.py --config configs/paper-4v2.toml --episodes 200

prints one JSON line per policy: capture rate (captured / evaders), success rate, mean return
per pursuer and mean episode length, over the same seeded episodes for both policies.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib

import numpy as np

import pursuit

REPO = pathlib.Path(__file__).resolve().parents[3]

# The egocentric layout (docs/design.md): 8 own features, then 3 neighbour slots and the
# evader slots, 6 numbers each: present, range/L, cos and sin of the bearing, own-frame velocity.
OWN, SLOT, NEIGHBOURS = 8, 6, 3
WALLS = slice(4, 8)  # distances to x = 0, x = W, y = 0, y = H, over L
EVADER = OWN + NEIGHBOURS * SLOT


def random_policy(rng: np.random.Generator):
    return lambda obs: rng.uniform(-1.0, 1.0, 2).astype(np.float32)


def chase(obs: np.ndarray) -> np.ndarray:
    cos_h, sin_h = float(obs[0]), float(obs[1])
    west, east, south, north = (float(d) for d in obs[WALLS])
    present, cos_b, sin_b = obs[EVADER], float(obs[EVADER + 2]), float(obs[EVADER + 3])
    bearing = math.atan2(sin_b, cos_b) if present > 0 else 0.0
    near = 0.1
    if min(west, east, south, north) < near:
        # World direction away from the closest walls, turned into the own frame.
        wx = (west < near) - (east < near)
        wy = (south < near) - (north < near)
        bearing = math.atan2(-sin_h * wx + cos_h * wy, cos_h * wx + sin_h * wy)
    # Proportional turn, saturating at a quarter turn of bearing error.
    return np.array([1.0, max(-1.0, min(1.0, bearing / (math.pi / 4)))], np.float32)


def play(env, policy, episodes: int, seed: int) -> dict:
    captured = successes = steps = 0
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total = 0.0
        infos = {}
        while env.agents:
            actions = {agent: policy(obs[agent]) for agent in env.agents}
            obs, rewards, _, _, infos = env.step(actions)
            total += sum(rewards.values()) / len(rewards)
            steps += 1
        last = next(iter(infos.values()))
        captured += last["captures"]
        successes += last["outcome"] == "success"
        returns.append(total)
    return {
        "capture_rate": captured / (episodes * env.num_evaders),
        "success_rate": successes / episodes,
        "mean_return": float(np.mean(returns)),
        "mean_steps": steps / episodes,
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default=str(REPO / "configs" / "paper-4v2.toml"))
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=1_000_000, help="episode k plays seed + k")
    args = parser.parse_args(argv)
    env = pursuit.parallel_env(config=args.config)
    if env.observation_space(env.possible_agents[0]).shape[0] != OWN + (NEIGHBOURS + env.num_evaders) * SLOT:
        parser.error("chase reads the egocentric observation; this config uses another encoding")
    results = {}
    for name, policy in (("random", random_policy(np.random.default_rng(args.seed))), ("chase", chase)):
        results[name] = play(env, policy, args.episodes, args.seed)
        print(json.dumps({"policy": name, "episodes": args.episodes, **results[name]}))
    return results


if __name__ == "__main__":
    main()
