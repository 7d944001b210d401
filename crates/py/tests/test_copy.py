"""Copies of the envs (pickle, copy.deepcopy, cloudpickle as SuperSuit's vector wrappers and
Ray use) step exactly like their originals: the same observations, rewards, flags and infos
step by step, through the episode's end and the seeds of the episodes after it."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import pursuit
from pursuit import _native

try:
    import cloudpickle
except ImportError:  # Ray ships its own copy
    from ray import cloudpickle


COPIERS = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
    "cloudpickle": lambda env: cloudpickle.loads(cloudpickle.dumps(env)),
}


def same(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            same(a[k], b[k])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            same(x, y)
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


@pytest.mark.parametrize("how", COPIERS)
def test_a_parallel_env_copy_steps_like_the_original(paper_4v2, how):
    env = pursuit.parallel_env(config=paper_4v2, render_mode="rgb_array")
    rng = np.random.default_rng(4)
    env.reset(seed=3)

    def actions():
        return {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.possible_agents}

    for _ in range(6):
        env.step(actions())
    twin = COPIERS[how](env)
    assert twin.agents == env.agents and twin.episode_seed == env.episode_seed
    same(twin.render(), env.render())
    for episode in range(3):
        while env.agents:
            act = actions()
            same(twin.step(act), env.step(act))
        same(twin.reset(), env.reset())  # the next episode seed carries over too
    assert env.episode_seed == twin.episode_seed


@pytest.mark.parametrize("how", COPIERS)
def test_a_vector_env_copy_steps_like_the_original(paper_4v2, how):
    for threads in (1, 2):
        vec = pursuit.vector_env(config=paper_4v2, num_envs=5, threads=threads)
        rng = np.random.default_rng(7)
        vec.reset(seed=11)
        for _ in range(20):
            vec.step(rng.uniform(-1, 1, (5, 4, 2)).astype(np.float32))
        twin = COPIERS[how](vec)
        ended = 0
        for _ in range(300):
            act = rng.uniform(-1, 1, (5, 4, 2)).astype(np.float32)
            a, b = vec.step(act), twin.step(act)
            same(b, a)
            ended += int(a[2].sum())
        assert ended > 5, "the copies went through their slots' resets"


def test_a_state_that_is_not_one_is_refused_by_name():
    with pytest.raises(pursuit.ConfigError, match="cannot restore the env"):
        _native.Env._from_state("{}")
    with pytest.raises(pursuit.ConfigError, match="cannot restore the vector env"):
        _native.VectorEnv._from_state("not json")
