"""``pursuit.evaluate``: the binary's own evaluation lines, an independent replay of a
callable policy's episodes through the ParallelEnv, and clear refusals."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import pursuit
from pursuit import _native


def test_baselines_give_the_binary_s_lines(pursuit_bin, paper_4v2):
    for policy in ("scripted", "random", "planner", "belief-planner", "search"):
        out = subprocess.run(
            [pursuit_bin, "eval", "--config", paper_4v2, "--policy", policy, "--strategy", "all",
             "--episodes", "20", "--seed", "7"],
            check=True, capture_output=True, text=True,
        ).stdout
        expected = [json.loads(line) for line in out.splitlines()]
        got = pursuit.evaluate(policy, paper_4v2, strategy="all", episodes=20, seed=7)
        assert got == expected, policy


def test_a_callable_policy_scores_what_its_episodes_replayed_by_hand_score(paper_4v2):
    def ahead(obs: np.ndarray) -> np.ndarray:
        # Full speed, turning toward the own evader: offset 29 is the sine of its bearing.
        turn = np.sign(obs[:, 29])
        return np.stack([np.ones(len(obs)), turn], axis=1)

    stats = pursuit.evaluate(ahead, paper_4v2, strategy="straight", episodes=15, seed=3, gamma=0.9)
    env = pursuit.parallel_env(config=paper_4v2, evader_strategy_kind="straight")
    captures, steps, plain, discounted = 0, 0, 0.0, 0.0
    for k in range(15):
        obs, infos = env.reset(seed=_native.derive_seed(3, k))
        t = 0
        while env.agents:
            batch = ahead(np.stack([obs[a] for a in env.agents]))
            obs, rewards, _, _, infos = env.step({a: batch[i] for i, a in enumerate(env.agents)})
            r = float(sum(rewards.values()))
            plain += r
            discounted += 0.9**t * r
            t += 1
        captures += infos["pursuer_0"]["captures"]
        steps += t
    assert stats["episodes"] == 15 and stats["strategy"] == "straight" and stats["gamma"] == 0.9
    # The statistics are printed to 10 significant digits, as the binary prints them.
    assert stats["capture_rate"] == pytest.approx(captures / (15 * env.num_evaders), rel=1e-9)
    assert stats["mean_steps"] == pytest.approx(steps / 15, rel=1e-9)
    # The env hands out float32 rewards; the evaluation sums its float64 terms.
    assert stats["mean_return"] == pytest.approx(plain / 15, rel=1e-5, abs=1e-3)
    assert stats["mean_discounted_return"] == pytest.approx(discounted / 15, rel=1e-5, abs=1e-3)


def test_bad_policies_strategies_and_plans_are_refused_by_name():
    with pytest.raises(ValueError, match="policy='clever'") as refused:
        pursuit.evaluate("clever")
    # The refusal lists every name evaluate accepts.
    for name in ("random", "scripted", "scripted-exit-aware", "planner", "belief-planner", "search", "search-oracle"):
        assert f"'{name}'" in str(refused.value), str(refused.value)
    with pytest.raises(ValueError, match="strategy='zigzag'"):
        pursuit.evaluate("scripted", strategy="zigzag")
    with pytest.raises(ValueError, match="episodes=0"):
        pursuit.evaluate("scripted", episodes=0)
    with pytest.raises(ValueError, match="gamma = 1.5"):
        pursuit.evaluate("scripted", episodes=1, gamma=1.5)
    with pytest.raises(ValueError, match="a baseline's name or a callable, got int"):
        pursuit.evaluate(3, episodes=1)
    with pytest.raises(pursuit.ConfigError, match="pursuers.count"):
        pursuit.evaluate("scripted", episodes=1, pursuers_count=1)


def test_a_callable_that_fails_stops_the_evaluation_with_its_own_error():
    with pytest.raises(ValueError, match=r"shape \(4, 3\), expected \(4, 2\)"):
        pursuit.evaluate(lambda obs: np.zeros((len(obs), 3)), episodes=2)

    def broken(obs):
        raise RuntimeError("the policy broke")

    with pytest.raises(RuntimeError, match="the policy broke"):
        pursuit.evaluate(broken, episodes=2)
    with pytest.raises(pursuit.ActionError, match="NaN"):
        pursuit.evaluate(lambda obs: np.full((len(obs), 2), np.nan), episodes=1)
