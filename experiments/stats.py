"""Shared by the table scripts: mean and 95 % interval half-width (Student's t) of a sample,
and a markdown table."""
import math

# Two-sided 97.5 % quantiles of Student's t for 1..10 degrees of freedom; normal beyond.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228]


def mean_ci(values):
    """(mean, half-width); the half-width is NaN for a single value."""
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((x - m) ** 2 for x in values) / (n - 1))
    return m, (T975[n - 2] if n - 2 < len(T975) else 1.96) * sd / math.sqrt(n)


def markdown_table(header, rows):
    """A markdown table: the header row, the rule, a line per row."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
