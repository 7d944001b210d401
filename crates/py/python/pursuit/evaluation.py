"""The toolkit's one evaluation from Python: the same episodes, statistics and JSON keys as
``pursuit eval`` (``pursuit_sim::evaluate`` underneath, no second implementation).

Episode k of an evaluation seeded with ``seed`` is ``derive_seed(seed, k)``, so two policies
evaluated with one seed meet the same initial states and evader draws. Both functions default
to ``pursuit eval``'s episodes: ``DEFAULT_EVAL_EPISODES`` (500) episodes of
``DEFAULT_EVAL_SEED`` (4000000, the report seed of experiments/seeds.toml, the results tables'
episodes); make choices on the development seed 1000000 instead.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping, Union

import numpy as np

from . import _native
from ._overrides import dotted_overrides

DEFAULT_EVAL_SEED: int = _native.DEFAULT_EVAL_SEED
DEFAULT_EVAL_EPISODES: int = _native.DEFAULT_EVAL_EPISODES

STRATEGIES = ("straight", "curve", "intelligent", "mix")

Policy = Union[str, Callable[[np.ndarray], Any]]


def evaluate(
    policy: Policy,
    config: str | None = None,
    strategy: str = "mix",
    episodes: int = DEFAULT_EVAL_EPISODES,
    seed: int = DEFAULT_EVAL_SEED,
    gamma: float = 0.98,
    overrides: Mapping[str, Any] | None = None,
    **keywords: Any,
) -> dict | list[dict]:
    """Plays ``episodes`` episodes of ``config`` (a preset TOML file; None is the paper's
    4-vs-2 scenario, overrides as in :func:`pursuit.parallel_env`) with every evader flying
    ``strategy`` and ``policy`` flying the pursuers; returns ``pursuit eval``'s statistics as a
    dict (capture, success, failure and truncation rates, mean steps, mean and discounted
    return), or a list of four for ``strategy="all"``.

    ``policy`` is ``"random"``, ``"scripted"``, ``"scripted-exit-aware"``, ``"planner"``,
    ``"belief-planner"``, ``"search"``, or a callable that takes the observations, an
    (n, obs_dim) float32 array, and returns the actions, an (n, 2) array in [-1, 1]. An error inside the callable stops the evaluation
    with that error.
    """
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes={episodes!r}: expected an integer >= 1")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed={seed!r}: expected an integer in [0, 2**64)")
    if strategy == "all":
        return [evaluate(policy, config, s, episodes, seed, gamma, overrides, **keywords) for s in STRATEGIES]
    act = policy
    if callable(policy):
        def act(obs: np.ndarray) -> np.ndarray:
            return np.ascontiguousarray(policy(obs), dtype=np.float32)
    line = _native.evaluate(
        act, str(strategy), int(episodes), int(seed), float(gamma),
        None if config is None else str(config), dotted_overrides(overrides, keywords),
    )
    return json.loads(line)


TeamPolicy = Callable[[np.ndarray], Any]


def evaluate_duel(
    env,
    pursuers: TeamPolicy,
    evaders: TeamPolicy,
    episodes: int = DEFAULT_EVAL_EPISODES,
    seed: int = DEFAULT_EVAL_SEED,
) -> dict:
    """Plays ``episodes`` episodes of the two-sided game (``evaders.policy = "learned"``,
    docs/model.md §9) in ``env``, a ``pursuit.parallel_env`` or any PettingZoo wrapper of one
    (SuperSuit's padding, say), episode k seeded ``derive_seed(seed, k)``. ``pursuers`` and
    ``evaders`` each take their team's observations stacked in agent order, (n, dim) and
    (m, dim), and return the team's actions; a policy with a ``reset()`` method (a
    :class:`pursuit.league.LeagueTeam`) has it called at each episode's start. Returns the keys of ``pursuit eval --pursuers
    --evaders``'s line: the share of evaders caught (captured or by the wall) with its 95 %
    interval, captured and exited, the share of episodes with an exit, the outcome rates, the
    mean length and each team's mean return per agent."""
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes={episodes!r}: expected an integer >= 1")
    teams = {
        "pursuer": [a for a in env.possible_agents if a.startswith("pursuer_")],
        "evader": [a for a in env.possible_agents if a.startswith("evader_")],
    }
    if not teams["evader"]:
        raise ValueError("evaluate_duel needs a learned-evader scenario (evaders.policy = \"learned\"); use evaluate")
    policies = {"pursuer": pursuers, "evader": evaders}
    m = len(teams["evader"])
    totals = dict.fromkeys(
        ("caught", "captured", "exited", "exit_episodes", "steps", "success", "failure", "truncated", "pursuer",
         "evader"),
        0.0,
    )
    shares = []
    for episode in range(int(episodes)):
        obs, _ = env.reset(seed=_native.derive_seed(int(seed), episode))
        # A mixed team (a league's meta-strategy) draws the member of this episode.
        for policy in policies.values():
            if hasattr(policy, "reset"):
                policy.reset()
        while env.agents:
            actions = {}
            for team, agents in teams.items():
                batch = np.asarray(policies[team](np.stack([obs[a] for a in agents])), dtype=np.float32)
                actions.update(zip(agents, batch))
            obs, rewards, _, _, infos = env.step(actions)
            for team, agents in teams.items():
                totals[team] += sum(rewards[a] for a in agents) / len(agents)
        info = infos[teams["evader"][0]]
        shares.append((info["captures"] + info["exits"]) / m)
        totals["caught"] += shares[-1]
        totals["captured"] += info["captures"] / m
        totals["exited"] += info["exits"] / m
        totals["exit_episodes"] += 1.0 if info["exits"] > 0 else 0.0
        totals["steps"] += info["t"]
        totals[info["outcome"]] += 1
    k = int(episodes)
    # The binary's interval (pursuit_sim's DuelStats): 1.96 standard errors of the
    # per-episode caught shares, 0 for one episode.
    interval = 1.96 * float(np.std(shares, ddof=1)) / np.sqrt(k) if k > 1 else 0.0
    stats = {
        "episodes": k,
        "caught_rate": totals["caught"] / k,
        "caught_interval": interval,
        "capture_rate": totals["captured"] / k,
        "exit_rate": totals["exited"] / k,
        "exit_episode_rate": totals["exit_episodes"] / k,
        "success_rate": totals["success"] / k,
        "failure_rate": totals["failure"] / k,
        "truncated_rate": totals["truncated"] / k,
        "mean_steps": totals["steps"] / k,
        "pursuer_mean_return": totals["pursuer"] / k,
        "evader_mean_return": totals["evader"] / k,
    }
    return {key: value if key == "episodes" else _printed(value) for key, value in stats.items()}


def _printed(x: float) -> float:
    """``x`` rounded to 10 significant digits, as the binary prints its floats
    (pursuit_runs::printed), so that 0.8325 reads 0.8325 here too."""
    return float(f"{float(x):.9e}")
