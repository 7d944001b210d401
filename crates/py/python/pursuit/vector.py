"""N environments stepped in one call, Gymnasium-vector style: numpy arrays of shape
(N, n, ...) in and out, automatic reset in the same step, and each ended episode's final
observation kept in ``infos["final_observation"]`` (valid where ``infos["_final_observation"]``).

Seeds: ``reset(seed=s)`` gives slot b the episode seeds of ``pursuit_sim::VecEnv::new(config,
N, s)``; ``reset()`` without a seed draws ``s`` from the operating system.
"""

from __future__ import annotations

import secrets
from typing import Any, Mapping

import numpy as np
from gymnasium.spaces import Box

from . import _native
from ._overrides import dotted_overrides

#: ``infos["outcome"]`` codes.
OUTCOMES = ("running", "success", "failure", "truncated")


def vector_env(config: str | None = None, num_envs: int = 1, threads: int = 1, overrides: Mapping[str, Any] | None = None, **keywords: Any) -> "PursuitVectorEnv":
    """``num_envs`` environments of one scenario (see :func:`pursuit.parallel_env` for
    ``config`` and overrides), stepped on ``threads`` threads with the GIL released."""
    return PursuitVectorEnv(config=config, num_envs=num_envs, threads=threads, overrides=overrides, **keywords)


class PursuitVectorEnv:
    """A batch of battlefields; ``step`` takes actions (N, n, 2) in [-1, 1]."""

    def __init__(self, config: str | None = None, num_envs: int = 1, threads: int = 1, overrides: Mapping[str, Any] | None = None, **keywords: Any):
        for name, value in (("num_envs", num_envs), ("threads", threads)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"{name}={value!r}: expected a positive integer")
        self._env = _native.VectorEnv(None if config is None else str(config), dotted_overrides(overrides, keywords), int(num_envs), int(threads), 0)
        self.num_envs = self._env.num_envs
        self.num_agents = self._env.n
        self.single_observation_space = Box(-np.inf, np.inf, (self.num_agents, self._env.obs_dim), np.float32)
        self.single_action_space = Box(-1.0, 1.0, (self.num_agents, 2), np.float32)
        self.observation_space = Box(-np.inf, np.inf, (self.num_envs, self.num_agents, self._env.obs_dim), np.float32)
        self.action_space = Box(-1.0, 1.0, (self.num_envs, self.num_agents, 2), np.float32)
        self._ready = False

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Restarts every environment; returns (observations (N, n, obs_dim), infos)."""
        if seed is None:
            seed = secrets.randbits(64)
        elif isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
            raise ValueError(f"seed={seed!r}: expected None or an integer in [0, 2**64)")
        self._ready = True
        return self._env.reset(int(seed)), {}

    def step(self, actions):
        """Returns (observations, rewards (N, n), terminated (N,), truncated (N,), infos)."""
        if not self._ready:
            raise _native.EpisodeOverError("step() before reset(): call reset() first")
        try:
            actions = np.ascontiguousarray(actions, dtype=np.float32)
        except (TypeError, ValueError) as e:
            raise _native.ActionError(f"actions are not an array of numbers: {e}") from None
        obs, rewards, terminated, truncated, final_obs, outcome, captures = self._env.step(actions)
        done = terminated | truncated
        infos = {
            "final_observation": final_obs,
            "_final_observation": done,
            "outcome": outcome,
            "captures": captures,
        }
        return obs, rewards, terminated, truncated, infos

    def episode_seeds(self) -> np.ndarray:
        """The seed of the episode each slot plays now (N,): ``parallel_env().reset(seed=s)``
        with it replays that slot's episode."""
        return self._env.episode_seeds()

    def close(self) -> None:
        pass
