#!/usr/bin/env python3
"""Runs training-and-evaluation jobs, one per core, each pinned with taskset (one thread).

    experiments/run_jobs.py JOBS_FILE [--workers N]

Each non-empty, non-comment line of JOBS_FILE is
    OUT PRESET ALGO SEED [--set KEY=VALUE ...]
and runs experiments/train-eval.sh (finished runs, those with OUT/eval.jsonl, are skipped).
"""
import argparse
import os
import shlex
import subprocess
import sys
import threading
import queue

here = os.path.dirname(os.path.abspath(__file__))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("jobs")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    jobs = queue.Queue()
    for line in open(args.jobs):
        line = line.strip()
        if line and not line.startswith("#"):
            jobs.put(shlex.split(line))
    failed = []

    def worker(core):
        while True:
            try:
                job = jobs.get_nowait()
            except queue.Empty:
                return
            out, preset, algo, seed, *rest = job
            if os.path.exists(os.path.join(out, "eval.jsonl")):
                continue
            os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
            cmd = [os.path.join(here, "train-eval.sh"), out, preset, algo, seed, str(core), *rest]
            with open(out + ".log", "w") as log:
                code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
            print(("ok " if code == 0 else "FAILED ") + out, flush=True)
            if code != 0:
                failed.append(out)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(args.workers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
