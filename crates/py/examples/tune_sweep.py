"""A Ray Tune sweep of `pursuit train` over training seeds and one hyperparameter.

Each trial runs the `pursuit` binary with `--set` overrides in its own trial folder and
reports every line of the run's `episodes.jsonl` to Tune as it is written (plus the mean
captures of the last 50 episodes, the sweep's metric, and the latest periodic evaluation when
there is one). At the end the best trial is printed.

    python crates/py/examples/tune_sweep.py --config configs/paper-4v2.toml \\
        --seeds 1 2 3 --actor-lr 0.005 0.001 --episodes 3000

On a Ray cluster, start it as usual (`ray start --head` on one machine, `ray start
--address=HEAD:6379` on the others, with the same RAY_AUTH_MODE=token and RAY_AUTH_TOKEN on
every machine and the driver: Ray 2.61 and later require a token, docs/python.md) and pass `--address auto` (on a cluster machine) or
`--address ray://HEAD:10001` (from outside). The preset's text travels with each trial; the
`pursuit` binary must exist at the same path on every machine (`--pursuit-bin`, e.g. on a
shared filesystem, or built with `cargo build --release` on each).
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

import ray
from ray import tune

REPO = pathlib.Path(__file__).resolve().parents[3]
#: Episodes averaged in the sweep's metric.
RECENT = 50


def default_binary() -> str | None:
    """`pursuit` on the PATH, else the checkout's build (cargo's target directory:
    $CARGO_TARGET_DIR when set, else target/ in the checkout), release before debug."""
    found = shutil.which("pursuit")
    if found:
        return found
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if not target.is_absolute():
        target = REPO / target
    for candidate in (target / "release" / "pursuit", target / "debug" / "pursuit"):
        if candidate.exists():
            return str(candidate)
    return None


def check_requests(binary: str, preset: str, param: str, values: list[str], extra: list[str]) -> None:
    """Each trial's preset and overrides, checked by the binary before Ray starts (one random
    episode each), so that a bad preset or value is one clear error, not failed trials."""
    for value in values:
        command = [binary, "eval", "--config", preset, "--policy", "random", "--episodes", "1",
                   "--set", f"{param}={value}"]
        for item in extra:
            command += ["--set", item]
        checked = subprocess.run(command, capture_output=True, text=True)
        if checked.returncode != 0:
            sys.exit(f"tune_sweep.py: {param}={value}: {checked.stderr.strip()}")


def train_trial(config: dict, preset_text: str) -> None:
    """One Tune trial: `pursuit train` in the trial folder, its episode lines reported live."""
    folder = pathlib.Path(tune.get_context().get_trial_dir())
    folder.mkdir(parents=True, exist_ok=True)
    preset = folder / "preset.toml"
    preset.write_text(preset_text)
    run = folder / "run"
    command = [
        config["pursuit_bin"], "train",
        "--config", str(preset),
        "--algo", config["algo"],
        "--seed", str(config["seed"]),
        "--episodes", str(config["episodes"]),
        "--out", str(run),
        "--set", f"{config['param']}={config['value']}",
    ]
    for item in config["extra_set"]:
        command += ["--set", item]
    log = open(folder / "pursuit.log", "w")
    process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
    recent: collections.deque = collections.deque(maxlen=RECENT)
    latest_eval: dict = {}
    offsets = {"episodes.jsonl": 0, "evals.jsonl": 0}

    def new_lines(name: str) -> list[dict]:
        path = run / name
        if not path.exists():
            return []
        with open(path, "rb") as f:
            f.seek(offsets[name])
            data = f.read()
        complete = data[: data.rfind(b"\n") + 1]  # a line still being written waits
        offsets[name] += len(complete)
        return [json.loads(line) for line in complete.splitlines() if line.strip()]

    def drain() -> None:
        for line in new_lines("evals.jsonl"):
            latest_eval.update({f"eval_{k}": v for k, v in line.items() if isinstance(v, (int, float))})
        for line in new_lines("episodes.jsonl"):
            recent.append(line["captures"])
            metrics = {k: v for k, v in line.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
            metrics["outcome"] = line["outcome"]
            metrics["recent_captures"] = sum(recent) / len(recent)
            metrics.update(latest_eval)
            tune.report(metrics)

    while process.poll() is None:
        drain()
        time.sleep(0.2)
    drain()
    log.close()
    if process.returncode != 0:
        tail = (folder / "pursuit.log").read_text()[-2000:]
        raise RuntimeError(f"`{' '.join(command)}` exited with {process.returncode}:\n{tail}")


def main(argv: list[str] | None = None) -> tune.ResultGrid:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default=str(REPO / "configs" / "paper-4v2.toml"), help="preset TOML file")
    parser.add_argument("--algo", default="m3ddpg", choices=["maddpg", "m3ddpg", "pso-m3ddpg"])
    parser.add_argument("--episodes", type=int, default=3000, help="rounds per trial")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--param", default="train.actor_lr", help="the swept key, as for `pursuit train --set`")
    parser.add_argument("--values", "--actor-lr", dest="values", nargs="+", default=["0.005", "0.001"], help="values of --param")
    parser.add_argument("--set", dest="extra_set", action="append", default=[], help="a fixed KEY=VALUE for every trial")
    parser.add_argument("--pursuit-bin", default=default_binary(),
                        help="the pursuit binary (default: `pursuit` on the PATH, else the checkout's cargo build)")
    parser.add_argument("--address", default=None, help="Ray cluster address (`auto`, `ray://host:10001`); none starts Ray here")
    parser.add_argument("--cpus-per-trial", type=float, default=1.0)
    parser.add_argument("--storage", default=None,
                        help="where Tune keeps the trial folders (default: Ray's own, ~/ray_results)")
    parser.add_argument("--name", default="pursuit-sweep")
    args = parser.parse_args(argv)

    if args.pursuit_bin is None or not os.access(args.pursuit_bin, os.X_OK):
        parser.error(f"--pursuit-bin {args.pursuit_bin} is not an executable; build it with `cargo build --release`"
                     " or give its path")
    if not pathlib.Path(args.config).is_file():
        parser.error(f"--config {args.config}: no such file")
    check_requests(args.pursuit_bin, args.config, args.param, args.values, args.extra_set)
    preset_text = pathlib.Path(args.config).read_text()
    if args.address:
        ray.init(address=args.address)
    elif not ray.is_initialized():
        ray.init(include_dashboard=False)

    param_space = {
        "pursuit_bin": os.path.abspath(args.pursuit_bin),
        "algo": args.algo,
        "episodes": args.episodes,
        "param": args.param,
        "extra_set": args.extra_set,
        "seed": tune.grid_search(args.seeds),
        "value": tune.grid_search(args.values),
    }
    tuner = tune.Tuner(
        # The preset's text goes through Ray's object store, so trials on other machines get it.
        tune.with_resources(tune.with_parameters(train_trial, preset_text=preset_text), {"cpu": args.cpus_per_trial}),
        param_space=param_space,
        tune_config=tune.TuneConfig(metric="recent_captures", mode="max"),
        run_config=tune.RunConfig(
            name=args.name, storage_path=os.path.abspath(args.storage) if args.storage else None, verbose=1
        ),
    )
    results = tuner.fit()
    summary = {"trials": len(results)}
    errors = [r.error for r in results if r.error]
    if errors:
        print(f"{len(errors)} trial(s) failed; the first: {errors[0]}", file=sys.stderr)
    if len(errors) == len(results):
        sys.exit("tune_sweep.py: every trial failed; no best trial to report")
    best = results.get_best_result(metric="recent_captures", mode="max", scope="last")
    if "recent_captures" not in best.metrics:
        sys.exit("tune_sweep.py: no trial reported an episode; no best trial to report")
    print(
        json.dumps(
            {
                **summary,
                "best_trial": best.path,
                "seed": best.config["seed"],
                args.param: best.config["value"],
                "recent_captures": best.metrics["recent_captures"],
                "episodes_reported": best.metrics["training_iteration"],
            }
        )
    )
    return results


if __name__ == "__main__":
    main()
