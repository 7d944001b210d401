"""The Rust battlefield against an independent numpy route: crates/sim/bench/numpy_env.py,
written from docs/model.md sections 1-6, replays trajectories that `pursuit eval --trajectories`
writes and must agree on every step (eq. 2, the evaders' manoeuvres, rewards, captures,
exits, the reset allocation and every re-allocation)."""

from __future__ import annotations

import importlib.util
import subprocess

import pytest

from conftest import CONFIGS, REPO

spec = importlib.util.spec_from_file_location("numpy_env", REPO / "crates/sim/bench/numpy_env.py")
numpy_env = importlib.util.module_from_spec(spec)
spec.loader.exec_module(numpy_env)

def trajectories(pursuit_bin, config, policy, out):
    subprocess.run(
        [pursuit_bin, "eval", "--config", str(config), "--policy", policy, "--episodes", "30", "--seed", "3", "--trajectories", str(out)],
        check=True,
        capture_output=True,
    )
    return out


@pytest.mark.parametrize("policy", ["random", "scripted"])
@pytest.mark.parametrize("preset", ["paper-2v2", "paper-4v2", "paper-4v2-inward", "variant"])
def test_numpy_reference_replays_the_rust_env(pursuit_bin, tmp_path, capsys, preset, policy):
    config = CONFIGS / f"{preset}.toml"
    if preset == "variant":
        # The other allocation rule, the paper's reward readings and a wide danger ramp.
        config = tmp_path / "variant.toml"
        config.write_text(numpy_env.variant((CONFIGS / "paper-4v2-inward.toml").read_text()))
    numpy_env.check(str(config), str(trajectories(pursuit_bin, config, policy, tmp_path / "t.jsonl")))
    assert '"check": "ok"' in capsys.readouterr().out


def test_numpy_reference_notices_a_different_reward(pursuit_bin, tmp_path):
    path = trajectories(pursuit_bin, CONFIGS / "paper-4v2-inward.toml", "scripted", tmp_path / "t.jsonl")
    other = tmp_path / "other.toml"
    other.write_text((CONFIGS / "paper-4v2-inward.toml").read_text().replace("team_bonus = 10.0", "team_bonus = 10.5"))
    with pytest.raises(SystemExit, match="rewards differs"):
        numpy_env.check(str(other), str(path))
