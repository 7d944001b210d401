"""The batched env: shapes and dtypes, automatic reset with the final observation kept, the
same numbers as the ParallelEnv slot by slot, thread-count independence and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import pursuit


def test_every_slot_plays_the_parallel_env_episode_of_its_seed(paper_4v2):
    vec = pursuit.vector_env(config=paper_4v2, num_envs=5)
    obs, infos = vec.reset(seed=31)
    assert obs.shape == (5, 4, 38) and obs.dtype == np.float32 and infos == {}
    singles = []
    for b, seed in enumerate(vec.episode_seeds()):
        env = pursuit.parallel_env(config=paper_4v2)
        first, _ = env.reset(seed=int(seed))
        np.testing.assert_array_equal(obs[b], np.stack([first[a] for a in env.possible_agents]))
        singles.append(env)
    rng = np.random.default_rng(4)
    ended = 0
    for _ in range(400):
        actions = rng.uniform(-1, 1, (5, 4, 2)).astype(np.float32)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        assert rewards.shape == (5, 4) and rewards.dtype == np.float32
        assert terminated.shape == truncated.shape == (5,) and terminated.dtype == np.bool_
        seeds = vec.episode_seeds()
        for b, env in enumerate(singles):
            o, r, te, tr, info = env.step({a: actions[b, k] for k, a in enumerate(env.possible_agents)})
            np.testing.assert_array_equal(rewards[b], [r[a] for a in env.possible_agents])
            assert terminated[b] == te["pursuer_0"] and truncated[b] == tr["pursuer_0"]
            assert infos["captures"][b] == len(info["pursuer_0"]["captured"])
            here = np.stack([o[a] for a in env.possible_agents])
            if terminated[b] or truncated[b]:
                ended += 1
                assert infos["_final_observation"][b]
                np.testing.assert_array_equal(infos["final_observation"][b], here)
                assert pursuit.vector.OUTCOMES[infos["outcome"][b]] == info["pursuer_0"]["outcome"]
                restarted, _ = env.reset(seed=int(seeds[b]))
                np.testing.assert_array_equal(obs[b], np.stack([restarted[a] for a in env.possible_agents]))
            else:
                assert not infos["_final_observation"][b] and infos["outcome"][b] == 0
                np.testing.assert_array_equal(obs[b], here)
    assert ended >= 5


def test_threads_do_not_change_the_numbers(paper_4v2):
    runs = []
    for threads in (1, 2):
        vec = pursuit.vector_env(config=paper_4v2, num_envs=70, threads=threads)
        vec.reset(seed=8)
        rng = np.random.default_rng(0)
        out = [vec.step(rng.uniform(-1, 1, (70, 4, 2)).astype(np.float32))[:4] for _ in range(50)]
        runs.append(out)
    for a, b in zip(*runs):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)


def test_float64_and_list_actions_are_accepted(paper_4v2):
    vec = pursuit.vector_env(config=paper_4v2, num_envs=2)
    vec.reset(seed=1)
    vec.step(np.zeros((2, 4, 2)))
    vec.step([[[0.0, 0.0]] * 4] * 2)


def test_bad_input_is_refused_and_changes_nothing(paper_4v2):
    a, b = (pursuit.vector_env(config=paper_4v2, num_envs=3) for _ in range(2))
    with pytest.raises(pursuit.EpisodeOverError, match="reset"):
        a.step(np.zeros((3, 4, 2), np.float32))
    a.reset(seed=5)
    b.reset(seed=5)
    nan = np.zeros((3, 4, 2), np.float32)
    nan[2, 1, 0] = np.nan
    with pytest.raises(pursuit.ActionError, match="a_v of pursuer p1 in env 2 is NaN"):
        a.step(nan)
    with pytest.raises(pursuit.ActionError, match=r"shape \[3, 4, 3\], expected \(3, 4, 2\)"):
        a.step(np.zeros((3, 4, 3), np.float32))
    with pytest.raises(pursuit.ActionError, match="not an array of numbers"):
        a.step("left")
    good = np.full((3, 4, 2), 0.25, np.float32)
    for x, y in zip(a.step(good)[:4], b.step(good)[:4]):
        np.testing.assert_array_equal(x, y)
    for bad in ({"num_envs": 0}, {"threads": 0}, {"num_envs": 2.5}):
        with pytest.raises(ValueError):
            pursuit.vector_env(config=paper_4v2, **bad)
    with pytest.raises(pursuit.ConfigError, match="`pursuers.count` = 4: must be at least evaders.count = 9"):
        pursuit.vector_env(config=paper_4v2, num_envs=2, evaders_count=9)
