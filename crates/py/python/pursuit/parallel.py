"""The PettingZoo ``ParallelEnv``: agents ``pursuer_0`` ... ``pursuer_{n-1}``; the evaders
are part of the environment and fly their manoeuvres (docs/model.md §4).

In a scenario with ``evaders.policy = "learned"`` (the two-sided game, docs/model.md §9) the
evaders are agents too: ``evader_0`` ... ``evader_{m-1}`` follow the pursuers in
``possible_agents``, each with its own observation space (``evader_obs_dim`` floats), its
reward and its infos (``reward_terms``: survive, capture, exit, distance; ``active``). An
evader out of the game (captured, or caught by the wall) stays an agent until the episode
ends: its actions are ignored and it earns 0.

The game is a team game: a capture of every evader (success) or any UAV leaving the field
(failure; in the two-sided game only a pursuer's exit) terminates every agent at once, the
step limit truncates every agent at once, and then ``agents`` is empty until the next
``reset``. Under the swarm rules (``episode.exit_rule = "swarm"``, the ``swarm-*`` presets)
an exit takes only that UAV out and the episode ends when no evader (or no pursuer) is left;
a pursuer out of the game stays an agent until then, as an evader does above: its actions
are ignored, it earns 0, sees zeros, and its infos say ``active: False``.

Seeds: ``reset(seed=s)`` plays episode ``s`` exactly as the Rust ``PursuitEnv::reset(s)``
does; each later ``reset()`` without a seed plays episode ``derive_seed(s, k)`` for
k = 1, 2, ...; a first ``reset()`` without any seed draws ``s`` from the operating system.
"""

from __future__ import annotations

import functools
import secrets
from typing import Any, Mapping

import gymnasium
import numpy as np
from gymnasium.spaces import Box
from pettingzoo import ParallelEnv

from . import _native
from ._overrides import dotted_overrides
from .render import HumanWindow


_steps_in_process = 0


def steps_in_process() -> int:
    """Steps taken by every ``parallel_env`` of this process so far: what tells, on a Ray
    cluster, that an EnvRunner (a process of its own) sampled."""
    return _steps_in_process


def parallel_env(config: str | None = None, render_mode: str | None = None, overrides: Mapping[str, Any] | None = None, **keywords: Any) -> "PursuitParallelEnv":
    """A PettingZoo ParallelEnv of the scenario in ``config`` (a preset TOML file; None is the
    paper's 4-vs-2 scenario) with scenario overrides (``pursuers_count=6`` or
    ``overrides={"pursuers.count": 6}``). Invalid values raise :class:`pursuit.ConfigError`."""
    return PursuitParallelEnv(config=config, render_mode=render_mode, overrides=overrides, **keywords)


class PursuitParallelEnv(ParallelEnv):
    """n pursuers hunting m evaders; see the module docstring for episodes and seeds."""

    metadata = {
        "name": "pursuit_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(self, config: str | None = None, render_mode: str | None = None, overrides: Mapping[str, Any] | None = None, **keywords: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected None, 'human' or 'rgb_array'")
        self._env = _native.Env(None if config is None else str(config), dotted_overrides(overrides, keywords))
        self.render_mode = render_mode
        self._pursuers = [f"pursuer_{i}" for i in range(self._env.n)]
        self._evaders = [f"evader_{j}" for j in range(self._env.m)] if self._env.learned_evaders else []
        self.possible_agents = self._pursuers + self._evaders
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        state_dim = self._env.state_dim + len(self._evaders) * self._env.evader_obs_dim
        self.state_space = Box(-np.inf, np.inf, (state_dim,), np.float32)
        self._seed_base: int | None = None
        self._episode = 0
        self._window: HumanWindow | None = None

    # Pickling and copy.deepcopy (SuperSuit's vector wrappers and Ray copy envs): the
    # native env carries the whole battlefield, its random stream included, so a copy steps
    # exactly like its original; a human render window is not copied (the copy opens its own).
    def __getstate__(self):
        state = self.__dict__.copy()
        state["_window"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)

    # Spaces are cached so that each agent always gets the very same object (PettingZoo
    # requires it: seeding a space must stick).
    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> Box:
        self._check_agent(agent)
        dim = self._env.evader_obs_dim if agent.startswith("evader_") else self._env.obs_dim
        return Box(-np.inf, np.inf, (dim,), np.float32)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> Box:
        self._check_agent(agent)
        return Box(-1.0, 1.0, (2,), np.float32)

    @property
    def num_evaders(self) -> int:
        """Number of evaders m."""
        return self._env.m

    @property
    def learned_evaders(self) -> bool:
        """The evaders are agents (``evaders.policy = "learned"``)."""
        return self._env.learned_evaders

    @property
    def config_toml(self) -> str:
        """The resolved scenario as TOML, every value spelled out."""
        return self._env.config_toml

    @property
    def episode_seed(self) -> int | None:
        """The seed of the current episode (None before the first reset)."""
        return self._current_seed if self._seed_base is not None else None

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
                raise ValueError(f"seed={seed!r}: expected None or an integer in [0, 2**64)")
            self._seed_base, self._episode = int(seed), 0
            self._current_seed = self._seed_base
        else:
            if self._seed_base is None:
                self._seed_base, self._episode = secrets.randbits(64), 0
                self._current_seed = self._seed_base
            else:
                self._episode += 1
                self._current_seed = _native.derive_seed(self._seed_base, self._episode)
        obs = self._env.reset(self._current_seed)
        self.agents = self.possible_agents[:]
        infos = self._infos()
        for info in infos.values():
            info["episode_seed"] = self._current_seed
        if self.render_mode == "human":
            self.render()
        return self._observations(obs), infos

    def step(self, actions: Mapping[str, Any]):
        if not self.agents:
            raise _native.EpisodeOverError("step() called with no live agents: the episode has ended (or reset() was never called); call reset()")
        if not isinstance(actions, Mapping):
            raise _native.ActionError(f"actions must be a dict of agent -> action, got {type(actions).__name__}")
        unknown = [a for a in actions if a not in self._index]
        if unknown:
            raise _native.ActionError(f"unknown agent(s) {unknown} in actions; the agents are {self.possible_agents}")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise _native.ActionError(f"no action for live agent(s) {missing}: every agent acts at every step")
        batch = np.empty((len(self.possible_agents), 2), dtype=np.float32)
        for agent, action in actions.items():
            try:
                row = np.asarray(action, dtype=np.float32)
            except (TypeError, ValueError) as e:
                raise _native.ActionError(f"action of {agent} ({action!r}) is not a pair of numbers: {e}") from None
            if row.shape != (2,):
                raise _native.ActionError(f"action of {agent} has shape {row.shape}, expected (2,): (a_v, a_alpha) in [-1, 1]")
            batch[self._index[agent]] = row
        n = len(self._pursuers)
        if self._evaders:
            obs, rewards, terminated, truncated = self._env.step(batch[:n], batch[n:])
            rewards = np.concatenate([rewards, self._env.evader_rewards()])
        else:
            obs, rewards, terminated, truncated = self._env.step(batch)
        global _steps_in_process
        _steps_in_process += 1
        infos = self._infos()
        agents = self.agents
        observations = self._observations(obs)
        reward = {agent: float(rewards[i]) for i, agent in enumerate(agents)}
        terminations = {agent: bool(terminated) for agent in agents}
        truncations = {agent: bool(truncated) for agent in agents}
        if terminated or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, reward, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The global state: every pursuer's observation in pursuer order, then (learned
        evaders) every evader's in evader order."""
        if not self._evaders:
            return self._env.state()
        return np.concatenate([self._env.state(), self._env.evader_observations().ravel()])

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        frame = self._env.render()
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = HumanWindow(frame.shape[1], frame.shape[0], self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self):
        if self._window is not None:
            self._window.close()
            self._window = None

    def _observations(self, pursuer_obs: np.ndarray) -> dict[str, np.ndarray]:
        observations = {agent: pursuer_obs[i] for i, agent in enumerate(self._pursuers)}
        if self._evaders:
            observations.update(zip(self._evaders, self._env.evader_observations()))
        return observations

    def _infos(self) -> dict[str, dict]:
        infos = dict(zip(self._pursuers, self._env.infos()))
        if self._evaders:
            infos.update(zip(self._evaders, self._env.evader_infos()))
        return infos

    def _check_agent(self, agent: str) -> None:
        if agent not in self._index:
            raise ValueError(f"unknown agent {agent!r}; the agents are {self.possible_agents}")
