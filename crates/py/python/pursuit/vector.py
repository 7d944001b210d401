"""N environments stepped in one call: a ``gymnasium.vector.VectorEnv`` with automatic reset
(``metadata["autoreset_mode"]``, ``AutoresetMode.SAME_STEP`` or ``NEXT_STEP``), so gymnasium's
vector wrappers run on it.

The arrays, for N environments of n pursuers:

* observations (N, n, obs_dim) float32; ``single_observation_space`` is one env's (n, obs_dim);
* actions (N, n, 2) in [-1, 1]; ``single_action_space`` is one env's (n, 2);
* rewards (N,) float32, the team's reward (every pursuer's summed, the paper's global
  reward), what gymnasium's wrappers expect; each pursuer's own is ``infos["agent_rewards"]``
  (N, n), and ``rewards="per_agent"`` makes it the step's rewards instead;
* terminated, truncated (N,) bool: a team game, every pursuer of an env ends together;
* with ``AutoresetMode.SAME_STEP`` (the default) an env whose episode ends starts its next one
  in the same step: the step's observation is the new episode's first, and
  ``infos["final_obs"]`` (N, n, obs_dim) holds the ended one's last, valid where
  ``infos["_final_obs"]`` (also under the older names ``final_observation`` and
  ``_final_observation``); with ``AutoresetMode.NEXT_STEP`` the step's observation is the
  ended episode's last, and the next step ignores that env's action and returns its next
  episode's first observation with zero rewards;
* ``infos["outcome"]`` and ``infos["captures"]`` (N,).

The two-sided game (``evaders.policy = "learned"``, docs/model.md §9) keeps these shapes
with a row per agent, the n pursuers then the m evaders (``num_pursuers`` tells where the
evaders start): observations (N, n + m, width) with each side's rows zero-padded to the
longer side's length, actions (N, n + m, 2). The step's rewards (N,) are the pursuers' team
reward; ``infos["evader_team_rewards"]`` (N,) is the evaders', ``infos["agent_rewards"]``
(N, n + m) every agent's, and ``infos["exits"]`` (N,) the evaders the wall caught.

Seeds: ``reset(seed=s)`` gives slot b the episode seeds of ``pursuit_sim::VecEnv::new(config,
N, s)``; ``reset()`` without a seed draws ``s`` from the operating system.
"""

from __future__ import annotations

import secrets
from typing import Any, Mapping

import numpy as np
from gymnasium.spaces import Box
from gymnasium.vector import AutoresetMode, VectorEnv

from . import _native
from ._overrides import dotted_overrides

#: ``infos["outcome"]`` codes.
OUTCOMES = ("running", "success", "failure", "truncated")


def vector_env(
    config: str | None = None,
    num_envs: int = 1,
    threads: int = 1,
    overrides: Mapping[str, Any] | None = None,
    rewards: str = "team",
    autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
    **keywords: Any,
) -> "PursuitVectorEnv":
    """``num_envs`` environments of one scenario (see :func:`pursuit.parallel_env` for
    ``config`` and overrides), stepped on ``threads`` threads with the GIL released;
    ``rewards`` is ``"team"`` (N,) or ``"per_agent"`` (N, n); ``autoreset_mode`` is
    ``AutoresetMode.SAME_STEP`` (the default, the fastest) or ``NEXT_STEP`` (which gymnasium's
    observation wrappers, ``NormalizeObservation`` among them, need)."""
    return PursuitVectorEnv(
        config=config,
        num_envs=num_envs,
        threads=threads,
        overrides=overrides,
        rewards=rewards,
        autoreset_mode=autoreset_mode,
        **keywords,
    )


class PursuitVectorEnv(VectorEnv):
    """A batch of battlefields; ``step`` takes actions (N, n, 2) in [-1, 1]."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        config: str | None = None,
        num_envs: int = 1,
        threads: int = 1,
        overrides: Mapping[str, Any] | None = None,
        rewards: str = "team",
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
        **keywords: Any,
    ):
        for name, value in (("num_envs", num_envs), ("threads", threads)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"{name}={value!r}: expected a positive integer")
        if rewards not in ("team", "per_agent"):
            raise ValueError(f"rewards={rewards!r}: expected 'team' or 'per_agent'")
        self._per_agent = rewards == "per_agent"
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"autoreset_mode={autoreset_mode!r}: expected AutoresetMode.SAME_STEP or NEXT_STEP") from None
        if mode not in (AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP):
            raise ValueError(f"autoreset_mode={mode!r}: expected AutoresetMode.SAME_STEP or NEXT_STEP")
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.render_mode = None
        self._env = _native.VectorEnv(
            None if config is None else str(config),
            dotted_overrides(overrides, keywords),
            int(num_envs),
            int(threads),
            0,
            mode == AutoresetMode.NEXT_STEP,
        )
        self.num_envs = self._env.num_envs
        self.num_agents = self._env.n
        #: Pursuers per env: rows 0..num_pursuers of every array; learned evaders follow.
        self.num_pursuers = self._env.pursuers
        self.learned_evaders = self._env.learned_evaders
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
        """Returns (observations, rewards, terminated (N,), truncated (N,), infos): rewards
        (N,) for the team, or (N, n) with ``rewards="per_agent"``."""
        if not self._ready:
            raise _native.EpisodeOverError("step() before reset(): call reset() first")
        try:
            actions = np.ascontiguousarray(actions, dtype=np.float32)
        except (TypeError, ValueError) as e:
            raise _native.ActionError(f"actions are not an array of numbers: {e}") from None
        obs, agent_rewards, terminated, truncated, final_obs, outcome, captures = self._env.step(actions)
        done = terminated | truncated
        infos = {"agent_rewards": agent_rewards, "outcome": outcome, "captures": captures}
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP:
            infos.update(final_obs=final_obs, _final_obs=done, final_observation=final_obs, _final_observation=done)
        if self.learned_evaders:
            split = self.num_pursuers
            infos["evader_team_rewards"] = agent_rewards[:, split:].sum(axis=1, dtype=np.float32)
            infos["exits"] = self._env.exits()
            team = agent_rewards[:, :split].sum(axis=1, dtype=np.float32)
        else:
            team = agent_rewards.sum(axis=1, dtype=np.float32)
        rewards = agent_rewards if self._per_agent else team
        return obs, rewards, terminated, truncated, infos

    def episode_seeds(self) -> np.ndarray:
        """The seed of the episode each slot plays now (N,): ``parallel_env().reset(seed=s)``
        with it replays that slot's episode."""
        return self._env.episode_seeds()

    # close() is gymnasium's: nothing to release, the native batch is freed with the object.
