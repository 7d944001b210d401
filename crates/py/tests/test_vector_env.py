"""The batched env: shapes and dtypes, automatic reset with the final observation kept, the
same numbers as the ParallelEnv slot by slot, thread-count independence and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import pursuit


def test_every_slot_plays_the_parallel_env_episode_of_its_seed(paper_4v2):
    vec = pursuit.vector_env(config=paper_4v2, num_envs=5, rewards="per_agent")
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


def test_it_is_a_gymnasium_vector_env_and_the_vector_wrappers_run_on_it(paper_4v2):
    import gymnasium
    from gymnasium.vector import AutoresetMode
    from gymnasium.wrappers.vector import NormalizeObservation, RecordEpisodeStatistics

    vec = pursuit.vector_env(config=paper_4v2, num_envs=4, autoreset_mode=AutoresetMode.NEXT_STEP)
    assert isinstance(vec, gymnasium.vector.VectorEnv)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert pursuit.vector_env(config=paper_4v2).metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert vec.single_observation_space.shape == (4, 38) and vec.single_action_space.shape == (4, 2)
    assert vec.observation_space.shape == (4, 4, 38) and vec.action_space.shape == (4, 4, 2)
    wrapped = NormalizeObservation(RecordEpisodeStatistics(vec))
    obs, _ = wrapped.reset(seed=5)
    assert obs.shape == (4, 4, 38)
    rng = np.random.default_rng(1)
    returns, lengths, seen = np.zeros(4), np.zeros(4, dtype=int), []
    restarting = np.zeros(4, dtype=bool)
    for _ in range(300):
        obs, rewards, terminated, truncated, infos = wrapped.step(rng.uniform(-1, 1, (4, 4, 2)).astype(np.float32))
        assert rewards.shape == (4,) and rewards.dtype == np.float32
        # The team reward is every pursuer's summed; the step after an ended episode restarts
        # that env with no reward and no termination.
        np.testing.assert_allclose(rewards, infos["agent_rewards"].sum(axis=1), rtol=1e-6)
        assert not (terminated | truncated)[restarting].any() and (rewards[restarting] == 0).all()
        returns[~restarting] += rewards[~restarting]
        lengths[~restarting] += 1
        restarting = terminated | truncated
        for b in np.flatnonzero(restarting):
            assert infos["_episode"][b]
            assert infos["episode"]["l"][b] == lengths[b]
            assert infos["episode"]["r"][b] == pytest.approx(returns[b], rel=1e-5, abs=1e-4)
            seen.append(b)
            returns[b], lengths[b] = 0.0, 0
    assert len(seen) >= 4, "RecordEpisodeStatistics saw the episodes end"
    # NormalizeObservation's running statistics have taken in the batches.
    assert wrapped.obs_rms.count > 100
    wrapped.close()
    assert vec.closed


def test_per_agent_rewards_stay_available(paper_4v2):
    vec = pursuit.vector_env(config=paper_4v2, num_envs=2, rewards="per_agent")
    vec.reset(seed=0)
    _, rewards, _, _, infos = vec.step(np.zeros((2, 4, 2), np.float32))
    assert rewards.shape == (2, 4)
    np.testing.assert_array_equal(rewards, infos["agent_rewards"])
    with pytest.raises(ValueError, match="rewards='mean'"):
        pursuit.vector_env(config=paper_4v2, rewards="mean")
    with pytest.raises(ValueError, match="autoreset_mode='sometimes'"):
        pursuit.vector_env(config=paper_4v2, autoreset_mode="sometimes")


def test_same_step_autoreset_runs_under_record_episode_statistics(paper_4v2):
    import gymnasium
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    # gymnasium 1.4 counts SAME_STEP episodes exactly; before it (ray[rllib] pins 1.2.2) the
    # wrapper assumes NEXT_STEP while stepping and so drops the first step of every episode
    # after a slot's first one (docs/python.md says to use NEXT_STEP with it there).
    exact = tuple(int(part) for part in gymnasium.__version__.split(".")[:2]) >= (1, 4)
    wrapped = RecordEpisodeStatistics(pursuit.vector_env(config=paper_4v2, num_envs=3))
    wrapped.reset(seed=2)
    rng = np.random.default_rng(3)
    lengths, ended_before, ends = np.zeros(3, int), np.zeros(3, bool), 0
    for _ in range(200):
        _, _, terminated, truncated, infos = wrapped.step(rng.uniform(-1, 1, (3, 4, 2)).astype(np.float32))
        lengths += 1
        done = terminated | truncated
        ends += int(done.sum())
        if done.any():
            expected = lengths - (0 if exact else ended_before.astype(int))
            np.testing.assert_array_equal(infos["_episode"], done)
            np.testing.assert_array_equal(infos["episode"]["l"][done], expected[done])
            lengths[done], ended_before[done] = 0, True
    assert ends >= 3 and len(wrapped.length_queue) == min(ends, wrapped.length_queue.maxlen)
