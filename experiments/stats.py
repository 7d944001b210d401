"""The intervals of the results tables (issue 42), each covering what varies in its number.

* A learner's rate is a mean over training runs evaluated on one shared set of episodes, so
  it varies with the runs and with the episodes. :func:`runs_and_episodes` resamples both: in
  each replicate the runs (with replacement), and the episodes (with replacement) shared by
  the resampled runs, as they are shared in the evaluation (a crossed design: an interval that
  resampled each run's episodes on its own would make the episodes' noise R times smaller).
* A baseline is one deterministic evaluation: :func:`episodes` resamples its episodes.
* Episodes are the unit, not evaders: the evaders of one episode share its initial state and
  its pursuers, so an episode's captures enter as one value (captured / evaders).
* A difference between two methods on the same episodes is paired: :func:`paired` resamples
  episode-wise differences, so that what the episodes share cancels.
* Cross-play intervals come from per-run means (:func:`mean_ci` over runs), never from the
  cells of a matrix taken as independent.

Every bootstrap is a percentile interval of ``REPLICATES`` replicates from ``random.Random``
seeded with ``SEED``, so a table renders the same digits on every machine (``random.choices``
without weights draws the same stream on every Python since 3.6).
"""
import math
import random

# Two-sided 97.5 % quantiles of Student's t for 1..10 degrees of freedom; normal beyond.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228]

REPLICATES = 2000
SEED = 20261222
LEVEL = 0.95


def mean_ci(values):
    """(mean, half-width) of Student's t; the half-width is NaN for a single value."""
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((x - m) ** 2 for x in values) / (n - 1))
    return m, (T975[n - 2] if n - 2 < len(T975) else 1.96) * sd / math.sqrt(n)


def _percentiles(estimates, level=LEVEL):
    """The (lower, upper) percentile interval of the replicates (nearest rank)."""
    xs = sorted(estimates)
    tail = (1.0 - level) / 2.0
    lo = xs[max(0, math.ceil(tail * len(xs)) - 1)]
    hi = xs[min(len(xs) - 1, math.ceil((1.0 - tail) * len(xs)) - 1)]
    return lo, hi


def _check_runs(runs):
    if not runs or any(not r for r in runs):
        raise ValueError("runs_and_episodes: every run needs at least one episode")
    n = len(runs[0])
    if any(len(r) != n for r in runs):
        raise ValueError("runs_and_episodes: the runs must share their episodes (equal counts), got "
                         + ", ".join(str(len(r)) for r in runs))
    return n


def runs_and_episodes(runs, replicates=REPLICATES, seed=SEED):
    """(mean, lower, upper): ``runs`` is a list of per-run lists of per-episode values, episode
    k the same episode in every run. Each replicate draws R runs and n episode indices with
    replacement and takes the mean of the drawn runs' values on the drawn episodes."""
    n = _check_runs(runs)
    r = len(runs)
    mean = sum(sum(run) for run in runs) / (r * n)
    rng = random.Random(seed)
    run_index, episode_index = range(r), range(n)
    estimates = []
    for _ in range(replicates):
        chosen_runs = rng.choices(run_index, k=r)
        chosen_episodes = rng.choices(episode_index, k=n)
        total = 0.0
        for i in chosen_runs:
            total += sum(map(runs[i].__getitem__, chosen_episodes))
        estimates.append(total / (r * n))
    return (mean, *_percentiles(estimates))


def episodes(values, replicates=REPLICATES, seed=SEED):
    """(mean, lower, upper) of one evaluation's per-episode values, episodes resampled."""
    return runs_and_episodes([list(values)], replicates, seed)


def paired(runs, reference, replicates=REPLICATES, seed=SEED):
    """(mean, lower, upper) of the difference runs - reference on the same episodes:
    ``runs`` as for :func:`runs_and_episodes` (or one list for a single evaluation),
    ``reference`` one per-episode list (a baseline), or per-run lists paired run by run."""
    if runs and not isinstance(runs[0], (list, tuple)):
        runs = [runs]
    if reference and isinstance(reference[0], (list, tuple)):
        if len(reference) != len(runs):
            raise ValueError(f"paired: {len(runs)} runs against {len(reference)} reference runs")
        diffs = [[a - b for a, b in zip(run, ref)] for run, ref in zip(runs, reference)]
        lengths = {len(run) for run in runs} | {len(ref) for ref in reference}
    else:
        diffs = [[a - b for a, b in zip(run, reference)] for run in runs]
        lengths = {len(run) for run in runs} | {len(reference)}
    if len(lengths) != 1:
        raise ValueError(f"paired: the two sides must share their episodes, got counts {sorted(lengths)}")
    return runs_and_episodes(diffs, replicates, seed)


def shares(row):
    """An EvalStats line's per-episode capture shares (captured / evaders), from its
    ``episode_captures`` (``pursuit eval --per-episode``)."""
    captures = row.get("episode_captures")
    if captures is None:
        raise ValueError(f"an evaluation line without episode_captures (made without --per-episode): "
                         f"{row.get('strategy')} over {row.get('episodes')} episodes")
    m = row["evaders"]
    return [c / m for c in captures]


def markdown_table(header, rows):
    """A markdown table: the header row, the rule, a line per row."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
