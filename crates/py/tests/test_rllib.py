"""RLlib's PPO (examples/rllib_ppo.py) runs two iterations with one EnvRunner and reports its
episode metrics, then evaluates the trained module beside the baselines."""

from __future__ import annotations

import json
import math
import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("ray.rllib", reason="needs the rllib extra; scripts/python-env.sh installs it")

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "rllib_ppo.py"


def run_example(*args: str) -> list[dict]:
    """The example's JSON lines for two iterations of 1000 env steps with one EnvRunner."""
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_DEDUP_LOGS="0")
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), "--iterations", "2", "--batch", "1000", "--workers", "1", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]


def test_two_iterations_report_episodes_and_evaluate(paper_4v2):
    lines = run_example("--config", paper_4v2, "--eval-episodes", "50")
    iterations = [line for line in lines if "iteration" in line]
    assert [line["iteration"] for line in iterations] == [1, 2]
    for line in iterations:
        assert line["env_steps"] >= 1000 and line["episodes"] > 0
        assert math.isfinite(line["episode_return_mean"]) and 1 <= line["episode_len_mean"] <= 500
    assert iterations[1]["env_steps_lifetime"] >= 2000
    evaluated = {line["policy"]: line for line in lines if "policy" in line}
    assert set(evaluated) == {"ppo", "random", "scripted"}
    assert all(line["episodes"] == 50 for line in evaluated.values())
    assert evaluated["scripted"]["capture_rate"] > evaluated["random"]["capture_rate"]


def test_a_bad_preset_fails_before_ray_starts(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[pursuers]\ncount = 0\n")
    done = subprocess.run([sys.executable, str(EXAMPLE), "--config", str(bad)], capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    assert "pursuers.count" in done.stderr and "Started a local Ray instance" not in done.stderr


def test_two_sided_trains_one_policy_per_team(paper_4v2):
    lines = run_example("--config", paper_4v2, "--two-sided", "--eval-episodes", "20")
    iterations = [line for line in lines if "iteration" in line]
    assert len(iterations) == 2
    # RLlib reports each team's policy separately.
    assert set(iterations[-1]["policy_returns_mean"]) == {"pursuers", "evaders"}
    evaluated = {line["policy"]: line for line in lines if "policy" in line}
    assert set(evaluated) == {"ppo-vs-ppo", "ppo-vs-random"}
    for line in evaluated.values():
        assert line["episodes"] == 20 and 0.0 <= line["caught_rate"] <= 1.0
        assert math.isfinite(line["pursuer_mean_return"]) and math.isfinite(line["evader_mean_return"])
