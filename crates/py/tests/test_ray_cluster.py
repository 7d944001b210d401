"""The RLlib example past one machine: a two-node Ray cluster on this machine (``ray start
--head`` on 127.0.0.1, a second node joining it with ``--address``), the example run against
it with one EnvRunner per node, both nodes seen sampling, and both nodes stopped.

As on a machine that has never run Ray: a fresh ``HOME`` (no ``~/.ray/`` token), and token
authentication (the default since Ray 2.61) with a token made for the test and given to every
node and client. The cluster runs in a network namespace whose only interface is loopback
(``ray_cluster_run.py`` under ``unshare``), so that every socket it opens is on 127.0.0.1 and
nothing it starts can be reached from, or reach, another address; the helper checks every
socket of the cluster's processes as well."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("ray.rllib", reason="needs the rllib extra; scripts/python-env.sh installs it")

HERE = pathlib.Path(__file__).resolve().parent
EXAMPLE = HERE.parents[0] / "examples" / "rllib_ppo.py"
NAMESPACE = ["unshare", "--user", "--map-root-user", "--net"]


def namespaces_available() -> bool:
    if shutil.which("unshare") is None:
        return False
    return subprocess.run([*NAMESPACE, "true"], capture_output=True).returncode == 0


def test_the_example_samples_on_both_nodes_of_a_cluster(paper_4v2):
    if not namespaces_available():
        # CI sets PURSUIT_REQUIRE_NETNS: there the test must run.
        if os.environ.get("PURSUIT_REQUIRE_NETNS"):
            pytest.fail("unshare --user --net is unavailable, and PURSUIT_REQUIRE_NETNS is set")
        pytest.skip("needs unshare --user --net (util-linux) to keep the cluster on loopback")
    done = subprocess.run(
        [*NAMESPACE, sys.executable, str(HERE / "ray_cluster_run.py"), paper_4v2, str(EXAMPLE)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    runners = result["env_runners"]
    assert len(runners) == 2, runners
    assert len({r["node"] for r in runners}) == 2, f"both runners on one node: {runners}"
    assert all(r["env_steps"] > 0 for r in runners), f"a node did not sample: {runners}"
    assert result["iteration"]["env_steps"] >= 400
    assert not result["still_up_after_stop"], "the cluster is still up after ray stop"
