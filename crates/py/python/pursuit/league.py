"""Trained teams of the two-sided game as team policies for :func:`pursuit.evaluate_duel`: a
two-sided run's actors, read from its checkpoint by the toolkit's own reader
(``pursuit._native.RunActor``, Rust's ``pursuit_runs::actor_file``: the tensors
``learner.net{side}.actor.l{k}.weight`` and ``.bias``), and a league's meta-strategy (``pursuit
league``; docs/design.md, "The league"), a member drawn per episode.

The actor is the toolkit's: ``relu`` hidden layers and a ``tanh`` output, each layer ``x @ W +
b``, rows zero-padded to its input width (the joint layout's). Its float32 sums run in another
order than the trainer's matrix kernel, so its actions match the binary's to rounding, not bit
for bit.
"""

from __future__ import annotations

import json
import os
from typing import Sequence

import numpy as np

from . import _native

SIDES = ("pursuers", "evaders")


class Actor:
    """One trained actor: observations (k, d) -> actions (k, 2) in [-1, 1]."""

    def __init__(self, native: "_native.RunActor"):
        self.native = native
        self.width = native.width

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(obs, np.float32)
        if x.ndim != 2:
            raise ValueError(f"observations of shape {x.shape}: expected (agents, at most {self.width})")
        return self.native(x)


def run_team(run: str, side: str, checkpoint: str = "last") -> Actor:
    """The ``side`` (``pursuers`` or ``evaders``) of the two-sided run folder ``run``, from its
    last checkpoint (``checkpoint="best"``: its best periodic evaluation's)."""
    if side not in SIDES:
        raise ValueError(f"side={side!r}: expected one of {SIDES}")
    meta_path = os.path.join(run, "checkpoint", "meta.json")
    if not os.path.isfile(meta_path):
        raise ValueError(f"{run}: no checkpoint/meta.json (not a run folder, or it has no checkpoint yet)")
    with open(meta_path) as f:
        nets = json.load(f).get("nets")
    if nets != 2:
        raise ValueError(f"{run}: not a two-sided run (its checkpoint has {nets} network sets, "
                         "a two-sided run has one per side)")
    return Actor(_native.RunActor(run, SIDES.index(side), checkpoint))


class LeagueTeam:
    """A league's meta-strategy for one side: each episode (:meth:`reset`, which
    :func:`pursuit.evaluate_duel` calls) draws a member by its probability, and that member's
    actor flies the whole episode."""

    def __init__(self, members: Sequence[Actor], weights: Sequence[float], seed: int = 0):
        weights = np.asarray(weights, float)
        if len(members) != len(weights) or len(members) == 0:
            raise ValueError(f"{len(members)} members with {len(weights)} probabilities")
        if not np.all(np.isfinite(weights)) or np.any(weights < 0) or abs(weights.sum() - 1.0) > 1e-6:
            raise ValueError(f"probabilities {weights.tolist()}: expected non-negative numbers summing to 1")
        self.members, self.weights = list(members), weights / weights.sum()
        self.rng = np.random.default_rng(seed)
        self.reset()

    def reset(self) -> None:
        self.current = int(self.rng.choice(len(self.members), p=self.weights))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.members[self.current](obs)


def league_team(league: str, side: str, seed: int = 0) -> LeagueTeam:
    """The ``side`` of the league folder ``league``: its members and its last meta-strategy."""
    if side not in SIDES:
        raise ValueError(f"side={side!r}: expected one of {SIDES}")
    state = json.loads(_native.league_state(league))
    names = state[side]
    weights = state["pursuer_strategy" if side == "pursuers" else "evader_strategy"]
    return LeagueTeam([run_team(os.path.join(league, n), side) for n in names], weights, seed)
