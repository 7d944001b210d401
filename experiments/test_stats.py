#!/usr/bin/env python3
"""experiments/stats.py's intervals on cases whose answers are worked out by hand.

    python3 experiments/test_stats.py
"""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stats  # noqa: E402


def sd_of_replicates(runs, replicates, seed=1):
    """The standard deviation of the crossed bootstrap's replicates, by the same draws."""
    import random

    rng = random.Random(seed)
    r, n = len(runs), len(runs[0])
    xs = []
    for _ in range(replicates):
        rs = rng.choices(range(r), k=r)
        ks = rng.choices(range(n), k=n)
        xs.append(sum(runs[i][k] for i in rs for k in ks) / (r * n))
    m = sum(xs) / len(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))


class Intervals(unittest.TestCase):
    def test_constant_values_give_a_zero_width_interval(self):
        self.assertEqual(stats.runs_and_episodes([[0.5] * 7] * 3), (0.5, 0.5, 0.5))
        self.assertEqual(stats.episodes([1.0] * 4), (1.0, 1.0, 1.0))

    def test_two_episodes_resampled_reach_both_ends(self):
        # One run, episodes [0, 1]: a replicate's mean is 0 (1/4), 0.5 (1/2) or 1 (1/4), so
        # the 2.5 % and 97.5 % points are 0 and 1.
        self.assertEqual(stats.episodes([0.0, 1.0]), (0.5, 0.0, 1.0))

    def test_two_runs_of_one_episode_resample_the_runs(self):
        # Runs [0] and [1]: the same distribution over the runs instead of the episodes.
        self.assertEqual(stats.runs_and_episodes([[0.0], [1.0]]), (0.5, 0.0, 1.0))

    def test_an_additive_case_has_the_variance_of_both_levels(self):
        # x[r][k] = a_r + b_k: a replicate is mean(drawn a) + mean(drawn b), two independent
        # draws, so its variance is var0(a) / R + var0(b) / n (var0: divided by the count).
        # a = 0, 0.2, 0.4, 0.6, 0.8: var0 = 0.08; b alternates 0 and 0.3: var0 = 0.0225.
        a = [0.0, 0.2, 0.4, 0.6, 0.8]
        b = [0.0, 0.3] * 10
        runs = [[ar + bk for bk in b] for ar in a]
        expected = math.sqrt(0.08 / 5 + 0.0225 / 20)
        self.assertAlmostEqual(sd_of_replicates(runs, 4000), expected, delta=0.05 * expected)
        mean, lo, hi = stats.runs_and_episodes(runs)
        self.assertAlmostEqual(mean, 0.4 + 0.15)
        # A percentile interval of a near-normal replicate distribution: about 1.96 sd each side.
        self.assertAlmostEqual((hi - lo) / 2, 1.96 * expected, delta=0.12 * expected)

    def test_shared_episodes_are_resampled_together(self):
        # Every run has the same values on the same episodes: the runs agree, so all the noise
        # is the episodes', and it must not shrink with the number of runs (an interval that
        # resampled each run's episodes alone would be sqrt(5) times narrower).
        b = [0.0, 1.0] * 25
        one = stats.episodes(b)
        five = stats.runs_and_episodes([b] * 5)
        self.assertAlmostEqual(five[2] - five[1], one[2] - one[1], delta=0.02)

    def test_a_paired_difference_cancels_what_the_episodes_share(self):
        # A method that always captures 0.1 more than the baseline on the same episode: the
        # difference is 0.1 with no width, however much the episodes vary.
        base = [0.0, 1.0, 0.5, 0.0, 1.0, 0.5]
        runs = [[x + 0.1 for x in base]] * 3
        mean, lo, hi = stats.paired(runs, base)
        self.assertAlmostEqual(mean, 0.1)
        self.assertAlmostEqual(lo, 0.1)
        self.assertAlmostEqual(hi, 0.1)
        self.assertEqual(stats.paired(base, base), (0.0, 0.0, 0.0))

    def test_unequal_episode_counts_are_refused(self):
        with self.assertRaises(ValueError):
            stats.runs_and_episodes([[0.0, 1.0], [1.0]])
        with self.assertRaises(ValueError):
            stats.paired([[0.0, 1.0]], [1.0])

    def test_shares_come_from_the_per_episode_captures(self):
        row = {"strategy": "mix", "episodes": 3, "evaders": 2, "episode_captures": [0, 1, 2]}
        self.assertEqual(stats.shares(row), [0.0, 0.5, 1.0])
        with self.assertRaises(ValueError):
            stats.shares({"strategy": "mix", "episodes": 3})

    def test_student_t_by_hand(self):
        # 0, 1: mean 0.5, sd 0.7071, t(1) = 12.706: 12.706 * 0.7071 / sqrt(2) = 6.353.
        m, h = stats.mean_ci([0.0, 1.0])
        self.assertEqual(m, 0.5)
        self.assertAlmostEqual(h, 6.353, places=3)
        self.assertTrue(math.isnan(stats.mean_ci([0.3])[1]))

    def test_the_same_seed_gives_the_same_digits(self):
        runs = [[0.0, 0.5, 1.0, 0.5], [0.5, 0.5, 1.0, 0.0]]
        self.assertEqual(stats.runs_and_episodes(runs), stats.runs_and_episodes(runs))



class Provenance(unittest.TestCase):
    """experiments/provenance.py: a table's footnote names its rows' builds."""

    def rows(self, *provs):
        import json
        import provenance

        return [provenance.tracked(json.loads(json.dumps({"capture_rate": 0.5, "provenance": p}),
                                              object_hook=provenance.Row)) for p in provs]

    def read(self, rows):
        import provenance

        with provenance.reading() as touched:
            for r in rows:
                r["capture_rate"]
        return provenance.footnote(touched)

    def test_one_commit_is_named_and_an_unread_row_is_not_counted(self):
        a = {"commit": "a" * 40, "clean": True, "profile": "release", "features": ""}
        b = {"commit": "b" * 40, "clean": True, "profile": "release", "features": ""}
        rows = self.rows(a, a, b)
        note, problems = self.read(rows[:2])
        self.assertEqual(note, "<sub>Rows: commit aaaaaaaaaa (release).</sub>")
        self.assertEqual(problems, [])
        note, _ = self.read(rows)
        self.assertIn("**Rows from 2 builds**", note)
        self.assertIn("aaaaaaaaaa (release): 2", note)

    def test_an_unclean_row_is_refused_and_a_row_without_record_is_marked(self):
        dirty = {"commit": "c" * 40, "clean": False, "profile": "release", "features": "avx512"}
        note, problems = self.read(self.rows(dirty, None))
        self.assertEqual(len(problems), 1)
        self.assertIn("unclean", problems[0])
        self.assertIn("no record: 1", note)
        self.assertIn("cccccccccc (release +avx512): 1", note)

    def test_nested_parts_count_as_their_row(self):
        import json
        import provenance

        row = provenance.tracked(json.loads(json.dumps(
            {"evals": [{"capture_rate": 0.4}], "provenance": {"commit": "d" * 40, "clean": True, "profile": "release"}}),
            object_hook=provenance.Row))
        with provenance.reading() as touched:
            dict.__getitem__(row, "evals")[0]["capture_rate"]
        self.assertEqual(len(touched), 1)
        self.assertEqual(provenance.footnote(touched)[0], "<sub>Rows: commit dddddddddd (release).</sub>")


if __name__ == "__main__":
    unittest.main()
