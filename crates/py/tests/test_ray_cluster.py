"""The RLlib example past one machine: a two-node Ray cluster on this machine (``ray start
--head`` on 127.0.0.1, a second node joining it with ``--address``), the example run against
it with one EnvRunner per node, both nodes seen sampling, and both nodes stopped."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import socket
import subprocess
import sys
import tempfile

import pytest

pytest.importorskip("ray.rllib", reason="needs the rllib extra; scripts/python-env.sh installs it")

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "rllib_ppo.py"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ray_cli() -> str:
    return str(pathlib.Path(sys.executable).with_name("ray"))


def test_the_example_samples_on_both_nodes_of_a_cluster(paper_4v2):
    port = free_port()
    address = f"127.0.0.1:{port}"
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_DEDUP_LOGS="0")
    # A short temp path: Ray's socket paths must stay under the OS's 107-byte limit.
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    # One CPU per node and one CPU per EnvRunner: the two runners can only go one per node.
    nodes = [
        [ray_cli(), "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--num-cpus=1",
         "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"],
        [ray_cli(), "start", f"--address={address}", "--node-ip-address=127.0.0.1", "--num-cpus=1",
         "--disable-usage-stats"],
    ]
    try:
        for command in nodes:
            started = subprocess.run(command, capture_output=True, text=True, timeout=180, env=env)
            assert started.returncode == 0, started.stderr[-3000:]
        done = subprocess.run(
            [sys.executable, str(EXAMPLE), "--config", paper_4v2, "--address", address, "--workers", "2",
             "--envs-per-worker", "1", "--iterations", "1", "--batch", "400", "--eval-episodes", "5"],
            capture_output=True,
            text=True,
            timeout=600,
            env=env,
        )
        assert done.returncode == 0, done.stderr[-3000:]
        lines = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
        runners = next(line["env_runners"] for line in lines if "env_runners" in line)
        assert len(runners) == 2, runners
        assert len({r["node"] for r in runners}) == 2, f"both runners on one node: {runners}"
        assert all(r["env_steps"] > 0 for r in runners), f"a node did not sample: {runners}"
        iteration = next(line for line in lines if line.get("iteration") == 1)
        assert iteration["env_steps"] >= 400
    finally:
        stopped = subprocess.run([ray_cli(), "stop", "--force"], capture_output=True, text=True, timeout=180, env=env)
        shutil.rmtree(temp, ignore_errors=True)
    assert stopped.returncode == 0, stopped.stderr[-3000:]
    status = subprocess.run([ray_cli(), "status", f"--address={address}"], capture_output=True, text=True, timeout=60, env=env)
    assert status.returncode != 0, "the cluster is still up after ray stop"
