"""Trained teams of the two-sided game as team policies for :func:`pursuit.evaluate_duel`: a
two-sided run's actors, read from its checkpoint (``checkpoint/networks.safetensors``, the
tensors ``learner.net{side}.actor.l{k}.weight`` and ``.bias``), and a league's meta-strategy
(``pursuit league``; docs/design.md, "The league"), a member drawn per episode.

The actor is the toolkit's: ``relu`` hidden layers and a ``tanh`` output, each layer ``x @ W +
b``, rows zero-padded to its input width (the joint layout's). Its float32 arithmetic is numpy's,
so its actions match the binary's to rounding, not bit for bit.
"""

from __future__ import annotations

import json
import os
import struct
from typing import Sequence

import numpy as np

SIDES = ("pursuers", "evaders")


def read_safetensors(path: str) -> dict[str, np.ndarray]:
    """Every float32 tensor of a safetensors file, by name."""
    with open(path, "rb") as f:
        raw = f.read()
    if len(raw) < 8:
        raise ValueError(f"{path}: not a safetensors file (shorter than its header length)")
    (length,) = struct.unpack("<Q", raw[:8])
    try:
        header = json.loads(raw[8 : 8 + length])
    except ValueError as e:
        raise ValueError(f"{path}: not a safetensors file ({e})") from None
    body = raw[8 + length :]
    tensors = {}
    for name, spec in header.items():
        if name == "__metadata__" or spec.get("dtype") != "F32":
            continue
        start, end = spec["data_offsets"]
        tensors[name] = np.frombuffer(body[start:end], dtype="<f4").reshape(spec["shape"])
    return tensors


class Actor:
    """One trained actor: observations (k, d) -> actions (k, 2) in [-1, 1]."""

    def __init__(self, layers: Sequence[tuple[np.ndarray, np.ndarray]]):
        self.layers = [(np.asarray(w, np.float32), np.asarray(b, np.float32).reshape(1, -1)) for w, b in layers]
        self.width = self.layers[0][0].shape[0]

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, np.float32)
        if x.ndim != 2 or x.shape[1] > self.width:
            raise ValueError(f"observations of shape {x.shape}: expected (agents, at most {self.width})")
        if x.shape[1] < self.width:
            x = np.pad(x, ((0, 0), (0, self.width - x.shape[1])))
        for k, (w, b) in enumerate(self.layers):
            x = x @ w + b
            if k + 1 < len(self.layers):
                x = np.maximum(x, 0.0)
        return np.tanh(x)


def run_team(run: str, side: str) -> Actor:
    """The ``side`` (``pursuers`` or ``evaders``) of the two-sided run folder ``run``, from its
    last checkpoint."""
    if side not in SIDES:
        raise ValueError(f"side={side!r}: expected one of {SIDES}")
    folder = os.path.join(run, "checkpoint")
    meta_path = os.path.join(folder, "meta.json")
    if not os.path.isfile(meta_path):
        raise ValueError(f"{run}: no checkpoint/meta.json (not a run folder, or it has no checkpoint yet)")
    with open(meta_path) as f:
        meta = json.load(f)
    if meta.get("nets") != 2:
        raise ValueError(f"{run}: not a two-sided run (its checkpoint has {meta.get('nets')} network sets, "
                         "a two-sided run has one per side)")
    tensors = read_safetensors(os.path.join(folder, "networks.safetensors"))
    prefix = f"learner.net{SIDES.index(side)}.actor"
    layers, k = [], 0
    while f"{prefix}.l{k}.weight" in tensors:
        layers.append((tensors[f"{prefix}.l{k}.weight"], tensors[f"{prefix}.l{k}.bias"]))
        k += 1
    if not layers:
        raise ValueError(f"{run}: its checkpoint has no {prefix}")
    return Actor(layers)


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
    path = os.path.join(league, "league.json")
    if not os.path.isfile(path):
        raise ValueError(f"{league}: no league.json (not a league folder, or its first stage has not finished)")
    with open(path) as f:
        state = json.load(f)
    names = state[side]
    weights = state["pursuer_strategy" if side == "pursuers" else "evader_strategy"]
    return LeagueTeam([run_team(os.path.join(league, n), side) for n in names], weights, seed)
