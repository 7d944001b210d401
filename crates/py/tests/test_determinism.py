"""Same seed, same actions, same everything: two Python envs against each other for 500
steps across episodes, and the Python env against the Rust binary's own rollout."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np

import pursuit


def test_two_envs_same_seed_500_steps(paper_4v2):
    envs = [pursuit.parallel_env(config=paper_4v2) for _ in range(2)]
    rngs = [np.random.default_rng(123) for _ in range(2)]
    outs = [e.reset(seed=2024) for e in envs]
    assert _same(outs[0], outs[1])
    episodes = 1
    for _ in range(500):
        if not envs[0].agents:
            outs = [e.reset() for e in envs]  # the next episode of the seeded stream
            assert _same(outs[0], outs[1])
            episodes += 1
        steps = []
        for env, rng in zip(envs, rngs):
            actions = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
            steps.append(env.step(actions))
        assert _same(steps[0], steps[1])
        assert envs[0].agents == envs[1].agents
    assert episodes >= 2, "500 random steps should cross at least one episode end"


def test_a_different_seed_gives_a_different_episode(paper_4v2):
    env = pursuit.parallel_env(config=paper_4v2)
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=2)
    assert not np.array_equal(a["pursuer_0"], b["pursuer_0"])


def test_same_trajectory_as_the_rust_binary(pursuit_bin, paper_4v2, tmp_path):
    """`pursuit rollout --policy random` writes each step's positions and the accelerations it
    applied; replaying those actions in the Python env from the episode's seed must give the
    same positions and rewards."""
    out = tmp_path / "t.jsonl"
    subprocess.run(
        [pursuit_bin, "rollout", "--config", paper_4v2, "--policy", "random", "--seed", "9", "--episodes", "3", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    env = pursuit.parallel_env(config=paper_4v2)
    a_alpha_max = math.pi / 6  # Table 1: the pursuers' turn-rate limit, symmetric
    compared = 0
    for line in lines:
        if line["kind"] == "header":
            env.reset(seed=line["seed"])
        elif line["kind"] == "step" and line["t"] == 0:
            _assert_positions(env, line)
        elif line["kind"] == "step":
            pursuers = [a for a in line["agents"] if a["id"].startswith("p")]
            actions = {f"pursuer_{k}": np.array([p["a_v"], p["a_alpha"] / a_alpha_max], np.float32) for k, p in enumerate(pursuers)}
            _, rewards, _, _, _ = env.step(actions)
            _assert_positions(env, line)
            for k in range(len(pursuers)):
                assert math.isclose(rewards[f"pursuer_{k}"], line["rewards"][f"p{k}"], rel_tol=1e-6, abs_tol=1e-5)
            compared += 1
        elif line["kind"] == "end":
            assert env._env.outcome == line["outcome"]
    assert compared > 30


def _assert_positions(env, line):
    states = np.concatenate([env._env.pursuer_states(), env._env.evader_states()])
    for row, agent in zip(states, line["agents"]):
        assert row[0] == agent["x"] and row[1] == agent["y"], (agent["id"], row, agent)
        assert row[2] == agent["v"] and row[3] == agent["heading"]


def _same(a, b) -> bool:
    from gymnasium.utils.env_checker import data_equivalence

    return data_equivalence(a, b)
