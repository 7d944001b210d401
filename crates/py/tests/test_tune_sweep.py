"""Smoke test of the Ray Tune sweep: two trials of a few episodes, every episode line reported."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("ray", reason="the sweep needs ray[tune]; scripts/test.sh installs it")

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "tune_sweep.py"


def test_two_trials_report_every_episode(pursuit_bin, paper_4v2, tmp_path):
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_DEDUP_LOGS="0")
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), "--config", paper_4v2, "--algo", "m3ddpg", "--episodes", "3",
         "--seeds", "1", "2", "--values", "0.001", "--pursuit-bin", pursuit_bin, "--storage", str(tmp_path / "tune")],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    best = json.loads(done.stdout.strip().splitlines()[-1])
    assert best["trials"] == 2 and best["seed"] in (1, 2) and best["train.actor_lr"] == "0.001"
    assert best["episodes_reported"] == 3
    trials = sorted((tmp_path / "tune" / "pursuit-sweep").glob("train_trial_*"))
    assert len(trials) == 2
    for trial in trials:
        episodes = (trial / "run" / "episodes.jsonl").read_text().splitlines()
        reported = [json.loads(line) for line in (trial / "result.json").read_text().splitlines()]
        assert len(episodes) == len(reported) == 3
        assert [r["episode"] for r in reported] == [json.loads(e)["episode"] for e in episodes]
        # The override reached the run's resolved config.
        assert "actor_lr = 0.001" in (trial / "run" / "config.toml").read_text()


def test_a_bad_value_is_refused_before_ray_starts(pursuit_bin, paper_4v2, tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), "--config", paper_4v2, "--episodes", "3", "--seeds", "1",
         "--values", "-1", "--pursuit-bin", pursuit_bin, "--storage", str(tmp_path / "tune")],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, RAY_USAGE_STATS_ENABLED="0"),
    )
    assert done.returncode != 0
    assert "train.actor_lr=-1" in done.stderr and "train.actor_lr" in done.stderr, done.stderr[-2000:]
    assert not (tmp_path / "tune").exists(), "no trial was started"
