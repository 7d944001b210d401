"""Bad input raises a ValueError subclass naming the problem and leaves the env as it was: after
each refused call the env steps exactly like a twin that never saw the bad call."""

from __future__ import annotations

import numpy as np
import pytest

import pursuit

GOOD = np.array([0.3, -0.4], np.float32)


def _twins(config):
    a, b = pursuit.parallel_env(config=config), pursuit.parallel_env(config=config)
    a.reset(seed=77)
    b.reset(seed=77)
    return a, b


def _step_both_and_compare(a, b):
    from gymnasium.utils.env_checker import data_equivalence

    actions = {agent: GOOD for agent in a.agents}
    assert data_equivalence(a.step(actions), b.step(actions))


@pytest.mark.parametrize(
    "bad, error, words",
    [
        ({"pursuer_0": [0.1, 0.2, 0.3]}, pursuit.ActionError, "shape (3,)"),
        ({"pursuer_0": [[0.1, 0.2]]}, pursuit.ActionError, "shape (1, 2)"),
        ({"pursuer_0": "fast"}, pursuit.ActionError, "pursuer_0"),
        ({"pursuer_0": [np.nan, 0.0]}, pursuit.ActionError, "a_v of pursuer p0"),
        ({"pursuer_2": [0.0, np.inf]}, pursuit.ActionError, "a_alpha of pursuer p2"),
        ({"pursuer_0": [0.0, -np.inf]}, pursuit.ActionError, "-inf"),
        ({"pursuer_9": GOOD}, pursuit.ActionError, "unknown agent(s) ['pursuer_9']"),
        ({"evader_0": GOOD}, pursuit.ActionError, "evader_0"),
        ("not a dict", pursuit.ActionError, "dict"),
    ],
)
def test_bad_actions_are_refused_and_change_nothing(paper_4v2, bad, error, words):
    a, b = _twins(paper_4v2)
    actions = {agent: GOOD for agent in a.agents}
    if isinstance(bad, dict):
        actions.update(bad)
    else:
        actions = bad
    with pytest.raises(error) as caught:
        a.step(actions)
    assert isinstance(caught.value, ValueError)
    assert words in str(caught.value), str(caught.value)
    _step_both_and_compare(a, b)


def test_a_missing_agent_is_named(paper_4v2):
    a, b = _twins(paper_4v2)
    with pytest.raises(pursuit.ActionError, match=r"no action for live agent\(s\) \['pursuer_3'\]"):
        a.step({agent: GOOD for agent in a.agents[:3]})
    _step_both_and_compare(a, b)


def test_huge_actions_are_clipped_to_the_limits(paper_4v2):
    a, b = _twins(paper_4v2)
    huge = {agent: np.array([1e30, -1e30], np.float32) for agent in a.agents}
    unit = {agent: np.array([1.0, -1.0], np.float32) for agent in b.agents}
    from gymnasium.utils.env_checker import data_equivalence

    assert data_equivalence(a.step(huge), b.step(unit))


def test_step_after_the_end_and_before_reset(paper_4v2):
    env = pursuit.parallel_env(config=paper_4v2)
    with pytest.raises(pursuit.EpisodeOverError, match="reset"):
        env.step({})
    env.reset(seed=3)
    while env.agents:
        env.step({agent: np.array([1.0, 1.0], np.float32) for agent in env.agents})
    with pytest.raises(pursuit.EpisodeOverError, match="episode has ended"):
        env.step({agent: GOOD for agent in env.possible_agents})
    obs, _ = env.reset(seed=3)  # and it plays again
    assert set(obs) == set(env.possible_agents)


@pytest.mark.parametrize(
    "keywords, words",
    [
        ({"pursuers_count": 1}, "`pursuers.count` = 1"),
        ({"episode_dt": -0.5}, "`episode.dt` = -0.5"),
        ({"episode_dt": float("nan")}, "`episode.dt` = NaN"),
        ({"field_width": float("inf")}, "`field.width` = inf"),
        ({"observation_encoding": "polar"}, "polar"),
        ({"pursuers_colour": "red"}, "colour"),
        ({"warp_speed": 9}, "unknown keyword `warp_speed`"),
        ({"overrides": {"pursuers.count.x": 1}}, "`count` is not a section"),
        ({"overrides": {"train.actor_lr": 0.1}}, "configure the trainer"),
        ({"pursuers_count": object()}, "is not a bool, int, float, str or list"),
        ({"pursuers_count": 2**70}, "does not fit in 64 bits"),
    ],
)
def test_invalid_overrides_name_the_key(paper_4v2, keywords, words):
    with pytest.raises(pursuit.ConfigError) as caught:
        pursuit.parallel_env(config=paper_4v2, **keywords)
    assert isinstance(caught.value, ValueError)
    assert words in str(caught.value), str(caught.value)


def test_override_message_matches_the_binary(paper_4v2, pursuit_bin):
    """The same bad value gives the same message from Python and from `pursuit --set`."""
    import subprocess

    with pytest.raises(pursuit.ConfigError) as caught:
        pursuit.parallel_env(config=paper_4v2, sensing_capture_radius=-3.0)
    done = subprocess.run(
        [pursuit_bin, "eval", "--config", paper_4v2, "--policy", "random", "--episodes", "1", "--set", "sensing.capture_radius=-3.0"],
        capture_output=True,
        text=True,
    )
    assert done.returncode != 0
    core = "invalid scenario config: `sensing.capture_radius` = -3: must be positive"
    assert core in str(caught.value) and core in done.stderr, (str(caught.value), done.stderr)


def test_missing_config_file_and_bad_render_mode(tmp_path):
    with pytest.raises(pursuit.ConfigError, match="cannot read config file .*nope.toml"):
        pursuit.parallel_env(config=str(tmp_path / "nope.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("[field]\nwidth = -1\n")
    with pytest.raises(pursuit.ConfigError, match=r"in config file .*bad.toml: invalid scenario config: `field.width` = -1"):
        pursuit.parallel_env(config=str(bad))
    with pytest.raises(ValueError, match="render_mode='ascii'"):
        pursuit.parallel_env(render_mode="ascii")
    with pytest.raises(ValueError, match="seed=-1"):
        pursuit.parallel_env().reset(seed=-1)
