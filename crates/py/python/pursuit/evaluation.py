"""The toolkit's one evaluation from Python: the same episodes, statistics and JSON keys as
``pursuit eval`` (``pursuit_sim::evaluate`` underneath, no second implementation).

Episode k of an evaluation seeded with ``seed`` is ``derive_seed(seed, k)``, so two policies
evaluated with one seed meet the same initial states and evader draws.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping, Union

import numpy as np

from . import _native
from ._overrides import dotted_overrides

STRATEGIES = ("straight", "curve", "intelligent", "mix")

Policy = Union[str, Callable[[np.ndarray], Any]]


def evaluate(
    policy: Policy,
    config: str | None = None,
    strategy: str = "mix",
    episodes: int = 200,
    seed: int = 0,
    gamma: float = 0.98,
    overrides: Mapping[str, Any] | None = None,
    **keywords: Any,
) -> dict | list[dict]:
    """Plays ``episodes`` episodes of ``config`` (a preset TOML file; None is the paper's
    4-vs-2 scenario, overrides as in :func:`pursuit.parallel_env`) with every evader flying
    ``strategy`` and ``policy`` flying the pursuers; returns ``pursuit eval``'s statistics as a
    dict (capture, success, failure and truncation rates, mean steps, mean and discounted
    return), or a list of four for ``strategy="all"``.

    ``policy`` is ``"random"``, ``"scripted"``, ``"scripted-exit-aware"``, ``"planner"``, or a
    callable that takes the observations, an (n, obs_dim) float32 array, and returns the
    actions, an (n, 2) array in [-1, 1]. An error inside the callable stops the evaluation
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
