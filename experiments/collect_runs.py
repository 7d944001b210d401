#!/usr/bin/env python3
"""Collects evaluated runs into one JSON Lines file of raw results, one line per run.

    experiments/collect_runs.py JOBS_FILE > docs/results/data/runs/NAME.jsonl

JOBS_FILE is run_jobs.py's (`OUT PRESET ALGO SEED [--set KEY=VALUE ...]`). Each line gives
the run's folder name, preset, algorithm, seed and overrides, its training wall time, episodes
and env steps (the last checkpoint's meta.json), the wall time of its first episode (a
clone's rounds included), and its evaluations: `evals` maps an
evaluation seed to the EvalStats lines of OUT/eval.jsonl (the report seed of
experiments/seeds.toml, each line with its episodes' captures) and, when present,
OUT/eval-last.jsonl (the same episodes, the last checkpoint rather than the best); `periodic`
holds the periodic evaluations (evals.jsonl). `provenance` is the evaluating binary's record
(OUT/eval-provenance.json) and `train_provenance` the training binary's
(OUT.train-provenance.json), experiments/provenance.py. The tables are rendered from these lines alone
(experiments/results_tables.py), so the run folders themselves need not be kept.
"""
import json
import os
import shlex
import sys

REPORT_SEED = os.environ.get("REPORT_SEED", "4000000")
EVAL_FILES = {REPORT_SEED: "eval.jsonl", f"{REPORT_SEED}-last": "eval-last.jsonl"}


def read_json(path):
    """A provenance file's record, or None where the run predates them."""
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        return json.load(f)


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    missing = []
    for line in open(sys.argv[1]):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        out, preset, algo, seed, *rest = shlex.split(line)
        if not os.path.isfile(os.path.join(out, "eval.jsonl")):
            missing.append(out)
            continue
        meta = json.load(open(os.path.join(out, "checkpoint", "meta.json")))
        evals = {
            seed_name: read_jsonl(os.path.join(out, name))
            for seed_name, name in EVAL_FILES.items()
            if os.path.isfile(os.path.join(out, name))
        }
        periodic = [
            {k: row[k] for k in ("episode", "env_steps", "episodes", "capture_rate", "success_rate", "wall_s") if k in row}
            for row in read_jsonl(os.path.join(out, "evals.jsonl"))
        ] if os.path.isfile(os.path.join(out, "evals.jsonl")) else []
        with open(os.path.join(out, "episodes.jsonl")) as f:
            first_episode = json.loads(f.readline())
        overrides = [rest[i + 1] for i in range(len(rest) - 1) if rest[i] == "--set"]
        print(json.dumps({
            "run": os.path.basename(out),
            "preset": preset,
            "algorithm": algo,
            "seed": int(seed),
            "set": overrides,
            "wall_s": meta.get("wall_s"),
            # A cloned actor's DAgger rounds run before the first episode: its wall time.
            "first_episode_wall_s": first_episode.get("wall_s"),
            "episodes": meta["episode"],
            "env_steps": meta.get("env_steps"),
            "evals": evals,
            "periodic": periodic,
            "provenance": read_json(os.path.join(out, "eval-provenance.json")),
            "train_provenance": read_json(out + ".train-provenance.json"),
        }, sort_keys=True))
    if missing:
        sys.exit("not evaluated yet: " + " ".join(missing))


if __name__ == "__main__":
    main()
