"""The two-node Ray cluster of test_ray_cluster.py, run inside a network namespace of its own
(``unshare --user --map-root-user --net``) in which the loopback interface is the only one:
every socket Ray opens there can only be on 127.0.0.1, whatever Ray binds to (Ray 2.61's GCS
and raylets listen on every interface). Prints one JSON line with the EnvRunners and the
first iteration; exits non-zero, with the reason on stderr, on any failure.

    python ray_cluster_run.py CONFIG EXAMPLE
"""

from __future__ import annotations

import fcntl
import ipaddress
import json
import os
import pathlib
import secrets
import socket
import struct
import subprocess
import sys
import tempfile


def bring_loopback_up() -> None:
    """A new network namespace starts with `lo` down: SIOCSIFFLAGS |= IFF_UP."""
    siocgifflags, siocsifflags, iff_up = 0x8913, 0x8914, 0x1
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        request = struct.pack("16sh", b"lo", 0)
        flags = struct.unpack("16sh", fcntl.ioctl(s, siocgifflags, request))[1]
        fcntl.ioctl(s, siocsifflags, struct.pack("16sh", b"lo", flags | iff_up))


def only_loopback_interface() -> bool:
    names = [line.split(":")[0].strip() for line in pathlib.Path("/proc/net/dev").read_text().splitlines()[2:]]
    return names == ["lo"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _address(hex_address: str) -> ipaddress._BaseAddress:
    """An address of /proc/net/tcp{,6}: little-endian 32-bit words in hex."""
    raw = bytes.fromhex(hex_address)
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))
    address = ipaddress.ip_address(words)
    return address.ipv4_mapped or address if isinstance(address, ipaddress.IPv6Address) else address


def cluster_sockets(marker: str) -> list[tuple[int, str, str, str]]:
    """(pid, state, local address, remote address) of every TCP socket held by a process whose
    command line names `marker` (the venv, where every Ray process of the test runs from)."""
    inodes: dict[str, int] = {}
    for proc in pathlib.Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            if marker not in (proc / "cmdline").read_bytes().decode(errors="replace"):
                continue
            for fd in (proc / "fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("socket:["):
                    inodes[target[8:-1]] = int(proc.name)
        except OSError:
            continue
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = pathlib.Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            local, remote, state, inode = fields[1], fields[2], fields[3], fields[9]
            if inode in inodes:
                found.append((inodes[inode], "listen" if state == "0A" else state, local, remote))
    return found


def assert_loopback_only(marker: str) -> int:
    """Every socket of the cluster on 127.0.0.0/8 or ::1 (a listener's remote side is 0);
    returns how many listeners were seen."""
    sockets = cluster_sockets(marker)
    listeners = 0
    for pid, state, local, remote in sockets:
        host = _address(local.split(":")[0])
        assert host.is_loopback, f"process {pid} has a socket on {host} ({state})"
        if state == "listen":
            listeners += 1
        else:
            peer = _address(remote.split(":")[0])
            assert peer.is_loopback or int(remote.split(":")[1], 16) == 0, (
                f"process {pid} connects to {peer}"
            )
    return listeners


def main(config: str, example: str) -> None:
    assert only_loopback_interface(), "not inside a namespace of its own: run it under unshare -rn"
    bring_loopback_up()
    ray = str(pathlib.Path(sys.executable).with_name("ray"))
    port = free_port()
    address = f"127.0.0.1:{port}"
    home = tempfile.mkdtemp(prefix="home")
    env = dict(
        os.environ,
        # As on a machine that has never run Ray: no ~/.ray/ and its token.
        HOME=home,
        RAY_USAGE_STATS_ENABLED="0",
        RAY_DEDUP_LOGS="0",
        # Token authentication (refused by `ray start` without a token since Ray 2.61): one
        # token for this cluster, given to every node and client; older Rays ignore it.
        RAY_AUTH_MODE="token",
        RAY_AUTH_TOKEN=secrets.token_hex(32),
    )
    # A short temp path: Ray's socket paths must stay under the OS's 107-byte limit.
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    # One CPU per node and one CPU per EnvRunner: the two runners can only go one per node.
    nodes = [
        [ray, "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--num-cpus=1",
         "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"],
        [ray, "start", f"--address={address}", "--node-ip-address=127.0.0.1", "--num-cpus=1",
         "--disable-usage-stats"],
    ]
    result = {}
    try:
        for command in nodes:
            started = subprocess.run(command, capture_output=True, text=True, timeout=180, env=env)
            assert started.returncode == 0, started.stderr[-3000:]
        result["listeners"] = assert_loopback_only(sys.prefix)
        assert result["listeners"] > 0, "no listening socket of the cluster was found"
        done = subprocess.run(
            [sys.executable, example, "--config", config, "--address", address, "--workers", "2",
             "--envs-per-worker", "1", "--iterations", "1", "--batch", "400", "--eval-episodes", "5"],
            capture_output=True,
            text=True,
            timeout=600,
            env=env,
        )
        assert done.returncode == 0, done.stderr[-3000:]
        assert_loopback_only(sys.prefix)
        lines = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
        result["env_runners"] = next(line["env_runners"] for line in lines if "env_runners" in line)
        result["iteration"] = next(line for line in lines if line.get("iteration") == 1)
    finally:
        stopped = subprocess.run([ray, "stop", "--force"], capture_output=True, text=True, timeout=180, env=env)
    assert stopped.returncode == 0, stopped.stderr[-3000:]
    status = subprocess.run([ray, "status", f"--address={address}"], capture_output=True, text=True, timeout=60, env=env)
    result["still_up_after_stop"] = status.returncode == 0
    print(json.dumps(result))


if __name__ == "__main__":
    main(*sys.argv[1:])
