"""pursuit: the multi-UAV pursuit-evasion battlefield of the Rust crate ``pursuit-sim``.

* :func:`parallel_env` -- a PettingZoo ``ParallelEnv`` over the n pursuers;
* :func:`vector_env` -- N environments stepped in one call, numpy arrays in and out;
* :func:`evaluate` -- ``pursuit eval``'s statistics of a baseline or any callable policy;
* :func:`evaluate_duel` -- both teams' policies against each other in the two-sided game;
* :func:`run_team`, :func:`league_team` -- a two-sided run's trained team, or a league's
  meta-strategy, as a team policy for :func:`evaluate_duel`;
* :func:`scenario_keys` -- every scenario key with its default.

Both take ``config`` (a preset TOML file, or None for the paper's 4-vs-2 scenario) and
scenario overrides as keywords (``pursuers_count=6``) or as ``overrides={"pursuers.count": 6}``,
validated exactly like the file. Errors are :class:`ConfigError`, :class:`ActionError` and
:class:`EpisodeOverError`, all subclasses of ``ValueError``.
"""

from __future__ import annotations

import json

from ._native import ActionError, ConfigError, EpisodeOverError
from ._native import scenario_keys as _scenario_keys
from .evaluation import DEFAULT_EVAL_EPISODES, DEFAULT_EVAL_SEED, evaluate, evaluate_duel
from .league import league_team, run_team
from .parallel import PursuitParallelEnv, parallel_env
from .vector import PursuitVectorEnv, vector_env

__all__ = [
    "DEFAULT_EVAL_EPISODES",
    "DEFAULT_EVAL_SEED",
    "ActionError",
    "ConfigError",
    "EpisodeOverError",
    "PursuitParallelEnv",
    "PursuitVectorEnv",
    "evaluate",
    "evaluate_duel",
    "league_team",
    "parallel_env",
    "run_team",
    "scenario_keys",
    "vector_env",
]


def scenario_keys() -> dict[str, object]:
    """Every dotted scenario key with its default value, as a Python value (a number, a
    string, a bool or a list): what ``parallel_env(**{key.replace('.', '_'): value})`` takes."""
    return {key: json.loads(value) for key, value in _scenario_keys()}
