"""The two-sided game from Python (docs/model.md §9): with ``evaders_policy="learned"`` the
evaders are PettingZoo agents with their own spaces, rewards and infos; PettingZoo's own API
and seed tests pass, a copy steps like its original, and bad evader actions are refused."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

import pursuit


def duel(paper_4v2, **keywords):
    return pursuit.parallel_env(config=paper_4v2, evaders_policy="learned", **keywords)


def unshielded(paper_4v2, **keywords):
    """The two-sided game without the wall shield, so an evader can fly out."""
    return duel(paper_4v2, duel_wall_margin=0.0, **keywords)


def test_parallel_api(paper_4v2):
    parallel_api_test(duel(paper_4v2), num_cycles=1000)


def test_parallel_seed(paper_4v2):
    parallel_seed_test(lambda: duel(paper_4v2), num_cycles=500)


def test_agents_spaces_rewards_and_infos(paper_4v2):
    env = unshielded(paper_4v2)
    assert env.possible_agents == ["pursuer_0", "pursuer_1", "pursuer_2", "pursuer_3", "evader_0", "evader_1"]
    assert env.observation_space("pursuer_0").shape == (38,)
    # 5 own + 5 per pursuer + 3 per other evader.
    assert env.observation_space("evader_1").shape == (5 + 5 * 4 + 3,)
    obs, infos = env.reset(seed=5)
    assert env.state().shape == env.state_space.shape == (4 * 38 + 2 * 28,)
    np.testing.assert_array_equal(env.state()[4 * 38 : 4 * 38 + 28], obs["evader_0"])
    # Evader 0 flies straight out of the field at full throttle; evader 1 idles.
    total = {agent: 0.0 for agent in env.possible_agents}
    while env.agents:
        actions = {a: np.zeros(2, np.float32) for a in env.agents}
        actions["evader_0"] = np.array([1.0, 0.0], np.float32)
        obs, rewards, terminations, truncations, infos = env.step(actions)
        for agent, r in rewards.items():
            total[agent] += r
        if not infos["evader_0"]["active"]:
            break
    info = infos["evader_0"]
    assert set(info["reward_terms"]) == {"survive", "capture", "exit", "distance"}
    # Episode 5: the wall catches evader 0 at step 43 with the pursuers still in the field.
    assert (info["exits"], info["captures"], info["t"], info["outcome"]) == (1, 0, 43, "running")
    assert info["reward_terms"]["exit"] == -20.0 and info["exited"] == [0]
    assert rewards["evader_0"] == pytest.approx(sum(info["reward_terms"].values()), abs=1e-5)
    # At most: 42 steps survived, the exit penalty, 5 m/s gained on the nearest pursuer each step.
    assert total["evader_0"] < 1.0 * 42 - 20.0 + 0.05 * 5.0 * 43
    assert infos["evader_1"]["active"] and env.agents
    # An evader out of the game earns nothing; the episode goes on for the others.
    _, rewards, *_ = env.step({a: np.ones(2, np.float32) for a in env.agents})
    assert rewards["evader_0"] == 0.0


def test_a_copy_steps_like_its_original(paper_4v2):
    env = duel(paper_4v2)
    env.reset(seed=11)
    rng = np.random.default_rng(0)
    for _ in range(5):
        env.step({a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
    twins = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    while env.agents:
        actions = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
        expected = env.step(actions)
        for twin in twins:
            got = twin.step(actions)
            for a, b in zip(expected[:4], got[:4]):
                assert a.keys() == b.keys()
                for agent in a:
                    np.testing.assert_array_equal(a[agent], b[agent])
            assert expected[4] == got[4]


def test_bad_evader_actions_are_refused_and_change_nothing(paper_4v2):
    env = duel(paper_4v2)
    env.reset(seed=2)
    actions = {a: np.zeros(2, np.float32) for a in env.agents}
    before = env.state().copy()
    with pytest.raises(pursuit.ActionError, match="evader_1"):
        env.step({k: v for k, v in actions.items() if k != "evader_1"})
    with pytest.raises(pursuit.ActionError, match="a_alpha of evader e1"):
        env.step({**actions, "evader_1": np.array([0.0, np.nan], np.float32)})
    with pytest.raises(pursuit.ActionError, match="shape"):
        env.step({**actions, "evader_0": np.zeros(3, np.float32)})
    np.testing.assert_array_equal(env.state(), before)
    env.step(actions)
    assert env._env.t == 1

    # A scripted scenario has no evader agents and refuses evader actions at the native layer.
    scripted = pursuit.parallel_env(config=paper_4v2)
    assert scripted.possible_agents == ["pursuer_0", "pursuer_1", "pursuer_2", "pursuer_3"]
    scripted.reset(seed=2)
    with pytest.raises(pursuit.ActionError, match="scripted"):
        scripted._env.step(np.zeros((4, 2), np.float32), np.zeros((2, 2), np.float32))


def test_scenario_keys_list_the_two_sided_keys():
    keys = pursuit.scenario_keys()
    assert keys["evaders.policy"] == "scripted"
    assert keys["duel.survive_reward"] == 1.0 and keys["duel.capture_penalty"] == 20.0
    assert isinstance(keys["pursuers.count"], int) and isinstance(keys["evaders.speed_range"], list)
    with pytest.raises(pursuit.ConfigError, match="duel.exit_penalty"):
        pursuit.parallel_env(duel_exit_penalty=float("nan"))


def test_vector_env_returns_both_sides_rows(paper_4v2):
    vec = pursuit.vector_env(config=paper_4v2, num_envs=3, evaders_policy="learned")
    assert (vec.num_agents, vec.num_pursuers, vec.learned_evaders) == (6, 4, True)
    obs, _ = vec.reset(seed=3)
    assert obs.shape == (3, 6, 38)
    # Row 4 of env 0 is evader 0's observation, zero-padded from its 28 floats.
    twin = pursuit.parallel_env(config=paper_4v2, evaders_policy="learned")
    first, _ = twin.reset(seed=int(vec.episode_seeds()[0]))
    np.testing.assert_array_equal(obs[0, 4, :28], first["evader_0"])
    assert not obs[0, 4, 28:].any()
    np.testing.assert_array_equal(obs[0, 0], first["pursuer_0"])
    rng = np.random.default_rng(1)
    for _ in range(50):
        actions = rng.uniform(-1, 1, (3, 6, 2)).astype(np.float32)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        agent = infos["agent_rewards"]
        np.testing.assert_allclose(rewards, agent[:, :4].sum(axis=1), rtol=1e-6)
        np.testing.assert_allclose(infos["evader_team_rewards"], agent[:, 4:].sum(axis=1), rtol=1e-6)
        assert infos["exits"].shape == (3,)
    with pytest.raises(pursuit.ActionError, match="expected"):
        vec.step(np.zeros((3, 4, 2), np.float32))
