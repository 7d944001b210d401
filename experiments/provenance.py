"""Provenance of the results data (issue 42): which build made each row, and what a table says
about the rows it read.

The scripts that write docs/results/data/ attach `pursuit provenance`'s record (commit, clean
tree, build profile and features, version, machine) to every row as ``provenance``
(:func:`of_binary` refuses a binary built from uncommitted code). The renderer loads rows as
:class:`Row`, which remembers the provenance of whatever row a table reads; after each table,
:func:`footnote` says which commits its rows come from, marks a table mixing commits, and
names rows of an unclean build, which the renderer refuses.
"""
import contextlib
import json
import os
import subprocess
import sys

_touched = None  # while a table renders: {id(top-level row): its provenance or None}


class Row(dict):
    """A data row (or an object inside one) that records, when read, the provenance of the
    top-level row it belongs to."""

    __slots__ = ("_origin",)

    def _note(self):
        if _touched is not None:
            origin = getattr(self, "_origin", None)
            key, prov = origin if origin is not None else (id(self), self.get_raw("provenance"))
            _touched[key] = prov

    def get_raw(self, key, default=None):
        return dict.get(self, key, default)

    def __getitem__(self, key):
        self._note()
        return dict.__getitem__(self, key)

    def get(self, key, default=None):
        self._note()
        return dict.get(self, key, default)


def _stamp(value, origin):
    """Gives every Row inside a top-level row that row's (id, provenance)."""
    if isinstance(value, Row):
        value._origin = origin
        for v in dict.values(value):
            _stamp(v, origin)
    elif isinstance(value, list):
        for v in value:
            _stamp(v, origin)


def tracked(row, provenance=None):
    """``row`` (parsed with ``object_hook=Row``) stamped as one top-level row; ``provenance``
    overrides its own ``provenance`` key (a JSON file whose record sits at its top)."""
    if isinstance(row, Row):
        prov = provenance if provenance is not None else row.get_raw("provenance")
        trained = row.get_raw("train_provenance")
        if prov is not None and trained is not None and not trained.get("clean"):
            # A run trained by an unclean build is unclean whatever evaluated it.
            prov = dict(prov, clean=False)
        _stamp(row, (id(row), prov))
    return row


def load_jsonl(path):
    """A JSON Lines data file, each line a tracked row."""
    with open(path) as f:
        return [tracked(json.loads(line, object_hook=Row)) for line in f if line.strip()]


def load_json(path):
    """A JSON data file, tracked as one row with its top-level ``provenance``."""
    with open(path) as f:
        return tracked(json.load(f, object_hook=Row))


@contextlib.contextmanager
def reading():
    """Collects the provenance of every row read inside the block: yields the dict filled."""
    global _touched
    previous, _touched = _touched, {}
    try:
        yield _touched
    finally:
        _touched = previous


def _label(prov):
    build = prov.get("profile", "?")
    if prov.get("features"):
        build += " +" + prov["features"]
    return f"{prov.get('commit', 'unknown')[:10]} ({build})"


def footnote(touched):
    """(the line under a table, problems): the commits of the rows it read; a table mixing
    commits says so; rows of an unclean build are a problem."""
    if not touched:
        return None, []
    recorded = [p for p in touched.values() if p is not None]
    legacy = len(touched) - len(recorded)
    problems = [f"rows of an unclean build (commit {p.get('commit', '?')[:10]}, uncommitted changes): "
                "make them again from a committed tree" for p in recorded if not p.get("clean")]
    counts = {}
    for p in recorded:
        counts[_label(p)] = counts.get(_label(p), 0) + 1
    parts = []
    if len(counts) == 1 and not legacy:
        parts.append(f"Rows: commit {next(iter(counts))}.")
    elif counts:
        listed = ", ".join(f"{label}: {n}" for label, n in sorted(counts.items()))
        parts.append(f"**Rows from {len(counts) + (1 if legacy else 0)} builds** ({listed}"
                     + (f", no record: {legacy}" if legacy else "") + ").")
    else:
        parts.append(f"Rows made before provenance was recorded (no commit on record, {legacy} rows).")
    return "<sub>" + " ".join(parts) + "</sub>", sorted(set(problems))


def of_binary(binary):
    """``binary provenance``'s record; exits naming the commit when the binary was built from
    uncommitted code, unless PURSUIT_ALLOW_UNCLEAN=1 (exploration, never committed data)."""
    out = subprocess.run([binary, "provenance"], check=True, capture_output=True, text=True).stdout
    prov = json.loads(out)
    if not prov["clean"] and os.environ.get("PURSUIT_ALLOW_UNCLEAN") != "1":
        sys.exit(f"{binary} was built from uncommitted code (commit {prov['commit'][:10]} plus changes): "
                 "commit, rebuild, and run again (PURSUIT_ALLOW_UNCLEAN=1 for a look that is not committed)")
    return prov


if __name__ == "__main__":
    # experiments/provenance.py BIN: the record, checked, as one JSON line (for shell scripts).
    print(json.dumps(of_binary(sys.argv[1]), sort_keys=True))
