"""Where the benchmark scripts leave their results: the machine they ran on, and a summary
written atomically to speed-NAME.json in the data folder. That folder is
docs/results/data/ (which experiments/results_tables.py renders into docs/results.md's speed
tables) only when PURSUIT_RECORD=1 is set; otherwise a folder of its own under the temporary
directory, so that a newcomer who runs a benchmark to measure leaves the repository as it was.

    python3 scripts/speed_record.py NAME < SUMMARY_JSON   # from a shell script
    python3 scripts/speed_record.py --dir                 # the data folder, for a shell script
    speed_record.write(NAME, summary)                     # from a script's own Python
    PURSUIT_RECORD=1 scripts/bench-python.sh              # to replace the committed data
"""
import datetime
import json
import os
import sys
import tempfile

COMMITTED = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs", "results", "data")


def data_dir():
    """docs/results/data/ with PURSUIT_RECORD=1, else TMPDIR/pursuit-bench/ (made)."""
    if os.environ.get("PURSUIT_RECORD") == "1":
        return COMMITTED
    path = os.path.join(tempfile.gettempdir(), "pursuit-bench")
    os.makedirs(path, exist_ok=True)
    return path


def machine():
    """The CPU model, the core count and today's date."""
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
    return {"machine": cpu, "cores": os.cpu_count(), "date": datetime.date.today().isoformat()}


def write(name, summary):
    """`summary` with the machine, as one JSON line in speed-NAME.json (replaced whole)."""
    path = os.path.join(data_dir(), f"speed-{name}.json")
    with open(path + ".partial", "w") as f:
        f.write(json.dumps({**summary, **machine()}, sort_keys=True) + "\n")
    os.replace(path + ".partial", path)
    print(f"wrote {path}" + ("" if path.startswith(COMMITTED) else " (PURSUIT_RECORD=1 writes docs/results/data/)"),
          file=sys.stderr)


if __name__ == "__main__":
    if sys.argv[1:] == ["--dir"]:
        print(data_dir())
    else:
        write(sys.argv[1], json.loads(sys.stdin.read()))
