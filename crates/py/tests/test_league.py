"""A league's meta-strategy and a two-sided run's trained teams from Python
(``pursuit.run_team``, ``pursuit.league_team``): a tiny league made by the binary, its runs'
teams playing the same two-sided game from Python as ``pursuit eval`` plays it, the league's
mixed teams drawing a member per episode, and the refusals."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pursuit

CONFIGS = Path(__file__).resolve().parents[3] / "configs"


@pytest.fixture(scope="module")
def tiny_league(pursuit_bin, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("league") / "league"
    subprocess.run(
        [pursuit_bin, "league", "--config", str(CONFIGS / "duel-4v2.toml"), "--out", str(out), "--iterations", "1",
         "--episodes", "2", "--init-episodes", "3", "--payoff-episodes", "4", "--set", "train.warmup_steps=200",
         "--set", "train.envs=2", "--set", "train.eval_episodes=2"],
        check=True, capture_output=True, text=True)
    return out


def duel_env():
    return pursuit.parallel_env(config=str(CONFIGS / "duel-4v2.toml"))


def test_a_run_s_teams_play_the_binary_s_game(pursuit_bin, tiny_league):
    run = tiny_league / "init"
    line = json.loads(subprocess.run(
        [pursuit_bin, "eval", "--pursuers", str(run), "--evaders", str(run), "--episodes", "20", "--seed", "5"],
        check=True, capture_output=True, text=True).stdout)
    got = pursuit.evaluate_duel(duel_env(), pursuit.run_team(str(run), "pursuers"),
                                pursuit.run_team(str(run), "evaders"), episodes=20, seed=5)
    # The same episodes and actors; numpy's float32 sums may round differently from the
    # binary's, which can move an episode that ends on a knife edge, so allow one of 40 evaders.
    assert abs(got["caught_rate"] - line["caught_rate"]) <= 1 / 40 + 1e-12, (got, line)
    assert abs(got["success_rate"] - line["success_rate"]) <= 1 / 20 + 1e-12, (got, line)
    # The same key set as the binary's line (less the names of who played).
    assert set(got) == set(line) - {"pursuers", "evaders"}, (sorted(got), sorted(line))
    assert abs(got["mean_steps"] - line["mean_steps"]) <= 5, (got, line)


def test_the_league_s_teams_draw_a_member_per_episode(tiny_league):
    state = json.loads((tiny_league / "league.json").read_text())
    team = pursuit.league_team(str(tiny_league), "evaders", seed=1)
    assert len(team.members) == len(state["evaders"]) == 2
    np.testing.assert_allclose(team.weights, state["evader_strategy"])
    drawn = set()
    for _ in range(200):
        team.reset()
        drawn.add(team.current)
    assert drawn == {k for k, w in enumerate(state["evader_strategy"]) if w > 0}
    # A pure meta-strategy flies its one member exactly.
    pure = pursuit.league.LeagueTeam(team.members, [0.0, 1.0])
    obs = np.random.default_rng(0).normal(size=(2, 28)).astype(np.float32)
    np.testing.assert_array_equal(pure(obs), team.members[1](obs))
    result = pursuit.evaluate_duel(duel_env(), pursuit.league_team(str(tiny_league), "pursuers"), team, episodes=4)
    assert 0.0 <= result["caught_rate"] <= 1.0


def test_what_is_refused(tiny_league, tmp_path):
    with pytest.raises(ValueError, match="not a league folder"):
        pursuit.league_team(str(tmp_path), "pursuers")
    with pytest.raises(ValueError, match="side='both'"):
        pursuit.league_team(str(tiny_league), "both")
    with pytest.raises(ValueError, match="no checkpoint"):
        pursuit.run_team(str(tmp_path), "pursuers")
    with pytest.raises(ValueError, match="summing to 1"):
        pursuit.league.LeagueTeam([pursuit.run_team(str(tiny_league / "init"), "evaders")], [float("nan")])
    bad = tmp_path / "bad"
    (bad / "checkpoint").mkdir(parents=True)
    (bad / "checkpoint" / "meta.json").write_text(json.dumps({"nets": 1}))
    with pytest.raises(ValueError, match="not a two-sided run"):
        pursuit.run_team(str(bad), "pursuers")
