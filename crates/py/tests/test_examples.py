"""The examples a user runs first: the baseline loop gives numbers, and the package is the
abi3 build that one wheel serves Python 3.9+ with."""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pursuit

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def test_baseline_loop_chase_beats_random(paper_4v2):
    results = _load("baseline_loop").main(["--config", paper_4v2, "--episodes", "100"])
    # Measured over 200 episodes: random 0.08, chase 0.34, the Rust scripted interceptor 0.385.
    assert results["random"]["capture_rate"] < 0.15
    assert results["chase"]["capture_rate"] > 0.25
    assert results["chase"]["mean_return"] > results["random"]["mean_return"] + 30


def test_the_native_module_is_an_abi3_build():
    assert pursuit._native.__file__.endswith(".abi3.so")
