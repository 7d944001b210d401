"""Stable-Baselines3's PPO through SuperSuit (examples/sb3_ppo.py) learns on a tiny budget."""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pytest

pytest.importorskip("stable_baselines3", reason="needs the sb3 extra; scripts/python-env.sh installs it")
pytest.importorskip("supersuit", reason="needs the sb3 extra; scripts/python-env.sh installs it")

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "sb3_ppo.py"


def _example():
    spec = importlib.util.spec_from_file_location("sb3_ppo", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    sys.modules["sb3_ppo"] = module
    spec.loader.exec_module(module)
    return module


def test_supersuit_vector_env_copies_the_env(paper_4v2):
    # concat_vec_envs_v1 deep-copies the ParallelEnv: each copy must step on its own.
    venv = _example().make_vec_env(paper_4v2, envs=3, seed=5)
    obs = venv.reset()
    assert obs.shape == (3 * 4, venv.observation_space.shape[0])
    # Copy i plays episode seed + i: the three copies start from different states.
    assert len({obs[4 * i].tobytes() for i in range(3)}) == 3


def test_ppo_beats_an_untrained_policy_on_a_tiny_budget(paper_4v2, tmp_path):
    # Measured, paper-4v2 mix on 200 episodes of seed 1000000: the untrained PPO policy
    # captures 0.105 (random 0.10); after 20k pursuer steps (about 4 s) 0.31, after 100k 0.37
    # (scripted 0.385).
    model_path = tmp_path / "ppo.zip"
    results = _example().main(
        ["--config", paper_4v2, "--steps", "20000", "--eval-episodes", "100", "--save", str(model_path)]
    )
    assert results["random"]["capture_rate"] < 0.15
    assert results["ppo"]["capture_rate"] > 0.2
    assert results["ppo"]["mean_return"] > results["random"]["mean_return"] + 100
    assert model_path.exists()


def test_two_sided_trains_both_teams_on_one_network(paper_4v2):
    example = _example()
    env = example.make_parallel_env(paper_4v2, two_sided=True)
    # Padded to the pursuers' 38 floats, plus the two-team indicator.
    assert env.observation_space("evader_0").shape == env.observation_space("pursuer_0").shape == (40,)
    results = example.main(["--config", paper_4v2, "--two-sided", "--steps", "10000", "--eval-episodes", "20"])
    assert set(results) == {"ppo-vs-ppo", "ppo-vs-random"}
    for stats in results.values():
        assert stats["episodes"] == 20
        assert 0.0 <= stats["capture_rate"] <= stats["caught_rate"] <= 1.0
        assert stats["success_rate"] + stats["failure_rate"] + stats["truncated_rate"] == pytest.approx(1.0)
