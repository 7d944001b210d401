"""PettingZoo's own conformance tests on the ParallelEnv, for the presets and for a scenario
the presets do not contain."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test, render_test
from pettingzoo.utils.conversions import parallel_to_aec

import pursuit


@pytest.mark.parametrize("preset", ["paper-4v2", "paper-2v2-inward", "swarm-16v8"])
def test_parallel_api(preset):
    from conftest import CONFIGS

    env = pursuit.parallel_env(config=str(CONFIGS / f"{preset}.toml"))
    parallel_api_test(env, num_cycles=1000)


def test_every_shipped_preset_opens():
    # Trainer sections ([train], [pso], [mappo]) are set aside, whatever a preset carries.
    from conftest import CONFIGS

    presets = sorted(CONFIGS.rglob("*.toml"))
    assert any(p.parent.name == "best" for p in presets) and any(p.name.startswith("swarm-") for p in presets)
    for path in presets:
        env = pursuit.parallel_env(config=str(path))
        env.reset(seed=0)
        assert env.agents, path


def test_swarm_rules_keep_a_pursuer_that_left_as_an_inactive_agent():
    # Under the swarm rules a pursuer's exit takes it out: it stays an agent, with zeros and
    # no reward, until the episode ends, and the episode goes on.
    from conftest import CONFIGS

    env = pursuit.parallel_env(config=str(CONFIGS / "swarm-16v8.toml"))
    env.reset(seed=3)
    straight = {a: np.array([1.0, 0.0], dtype=np.float32) for a in env.agents}
    gone = set()
    for _ in range(1000):
        obs, rewards, terminations, truncations, infos = env.step(straight)
        gone = {a for a, info in infos.items() if not info["active"]}
        if gone or not env.agents:
            break
    assert gone, "a pursuer flying straight leaves the field"
    if env.agents:
        assert env.agents == env.possible_agents
        obs, rewards, *_ = env.step(straight)
        for a in gone:
            assert not obs[a].any() and rewards[a] == 0.0


def test_parallel_api_on_an_unshipped_scenario():
    env = pursuit.parallel_env(pursuers_count=6, evaders_count=3, field_width=800.0, episode_dt=0.5, observation_encoding="paper")
    assert env.possible_agents == [f"pursuer_{i}" for i in range(6)]
    parallel_api_test(env, num_cycles=1000)


def test_parallel_api_with_a_fixed_number_of_evader_slots():
    # observation.evader_slots = 2: the own evader and the nearest other, 8 + 18 + 12 numbers
    # (egocentric) whatever the number of evaders.
    env = pursuit.parallel_env(pursuers_count=8, evaders_count=6, observation_evader_slots=2)
    assert env.observation_space("pursuer_0").shape == (38,)
    parallel_api_test(env, num_cycles=500)


def test_parallel_seed(paper_4v2):
    parallel_seed_test(lambda: pursuit.parallel_env(config=paper_4v2), num_cycles=500)


def test_render_rgb_array_and_human(paper_4v2):
    def make(render_mode=None):
        return parallel_to_aec(pursuit.parallel_env(config=paper_4v2, render_mode=render_mode))

    render_test(make)


def test_rgb_frame_shows_the_agents_where_they_are(paper_4v2):
    env = pursuit.parallel_env(config=paper_4v2, render_mode="rgb_array", field_width=1000.0)
    env.reset(seed=5)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (300, 600, 3)  # 1000 m x 500 m field
    # Every pursuer's centre pixel is pursuer blue.
    scale = 599 / 1000.0
    for x, y, _, _ in env._env.pursuer_states():
        col, row = int(round(x * scale)), int(round(299 - y * scale))
        assert tuple(frame[row, col]) == (31, 119, 180), (x, y)
    blue = np.all(frame == np.array([31, 119, 180], np.uint8), axis=-1).sum()
    assert blue >= 4 * 50  # four discs of radius 4.5 px


def test_spaces_state_and_infos(paper_4v2):
    env = pursuit.parallel_env(config=paper_4v2)
    obs, infos = env.reset(seed=11)
    agent = env.possible_agents[0]
    assert env.observation_space(agent).shape == (38,) and env.observation_space(agent).dtype == np.float32
    assert env.action_space(agent).low.tolist() == [-1.0, -1.0] and env.action_space(agent).high.tolist() == [1.0, 1.0]
    state = env.state()
    assert state.shape == env.state_space.shape == (4 * 38,)
    np.testing.assert_array_equal(state, np.concatenate([obs[a] for a in env.possible_agents]))
    _, rewards, _, _, infos = env.step({a: np.array([0.5, -0.2], np.float32) for a in env.agents})
    for a in env.possible_agents:
        terms = infos[a]["reward_terms"]
        assert set(terms) == {"distance", "alignment", "capture", "boundary", "team", "danger"}
        # eq. 31: the reward is the sum of its terms.
        assert rewards[a] == pytest.approx(sum(terms.values()), rel=1e-6, abs=1e-5)
        assert infos[a]["target"] in (0, 1)
        assert infos[a]["outcome"] == env._env.outcome and infos[a]["t"] == 1
