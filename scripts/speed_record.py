"""Where the benchmark scripts leave their results: the machine they ran on, and a summary
written atomically to docs/results/data/speed-NAME.json, which experiments/results_tables.py
renders into docs/results.md's speed tables.

    python3 scripts/speed_record.py NAME < SUMMARY_JSON   # from a shell script
    speed_record.write(NAME, summary)                     # from a script's own Python
"""
import datetime
import json
import os
import sys

DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs", "results", "data")


def machine():
    """The CPU model, the core count and today's date."""
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
    return {"machine": cpu, "cores": os.cpu_count(), "date": datetime.date.today().isoformat()}


def write(name, summary):
    """`summary` with the machine, as one JSON line in speed-NAME.json (replaced whole)."""
    path = os.path.join(DATA, f"speed-{name}.json")
    with open(path + ".partial", "w") as f:
        f.write(json.dumps({**summary, **machine()}, sort_keys=True) + "\n")
    os.replace(path + ".partial", path)


if __name__ == "__main__":
    write(sys.argv[1], json.loads(sys.stdin.read()))
