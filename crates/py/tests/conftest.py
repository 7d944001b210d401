"""Shared fixtures: the repository's presets and the `pursuit` binary for parity checks."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
CONFIGS = REPO / "configs"

# A display-less pygame for render_mode="human" (PettingZoo's render test opens one).
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


@pytest.fixture(scope="session")
def paper_4v2() -> str:
    return str(CONFIGS / "paper-4v2.toml")


@pytest.fixture(scope="session")
def pursuit_bin() -> str:
    """The `pursuit` binary: $PURSUIT_BIN, else {$CARGO_TARGET_DIR or target}/{release,debug}/pursuit,
    else built."""
    explicit = os.environ.get("PURSUIT_BIN")
    if explicit:
        return explicit
    target = REPO / os.environ.get("CARGO_TARGET_DIR", "target")
    for profile in ("release", "debug"):
        candidate = target / profile / "pursuit"
        if candidate.exists():
            return str(candidate)
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.fail("no pursuit binary: set PURSUIT_BIN or build it with `cargo build --bin pursuit`")
    subprocess.run([cargo, "build", "-q", "--bin", "pursuit"], cwd=REPO, check=True)
    return str(target / "debug" / "pursuit")
