#!/usr/bin/env python3
"""Tests of experiments/results_tables.py on a small made-up data folder: a table renders
from its data, `--check` fails when a table and its data disagree, on an unknown or unclosed
marker, and when a table's own section repeats one of its rates in prose (but not an
interval's half-width, and not another section's prose).

    python3 experiments/test_results_tables.py
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import results_tables  # noqa: E402

MARK = "<!-- table: {} (experiments/results_tables.py; do not edit by hand) -->"


def stats(strategy, capture):
    return {"strategy": strategy, "capture_rate": capture, "success_rate": capture / 2, "episodes": 500}


def make_data(root):
    data = os.path.join(root, "docs", "results", "data")
    os.makedirs(os.path.join(data, "runs"))
    with open(os.path.join(data, "baselines.jsonl"), "w") as f:
        for preset in results_tables.PRESETS:
            for policy, base in (("random", 0.1), ("scripted", 0.4), ("scripted-exit-aware", 0.41), ("planner", 0.45),
                                 ("search", 0.47)):
                for seed in (1000000, 2000000):
                    for k, s in enumerate(results_tables.STRATEGIES):
                        row = stats(s, base + k / 1000)
                        row.update(preset=preset, policy=policy, seed=seed)
                        f.write(json.dumps(row) + "\n")
    with open(os.path.join(data, "bounds.jsonl"), "w") as f:
        for preset in results_tables.PRESETS:
            for s in ("straight", "curve"):
                f.write(json.dumps({"preset": preset, "strategy": s, "bound": 0.6, "turn_aware": 0.55, "evaders": 1000,
                                    "seed": 1000000, "episodes": 500,
                                    "removed_by_exit_rule": 7, "removed_by_exit_rule_turn_aware": 9}) + "\n")
    with open(os.path.join(data, "runs", "main.jsonl"), "w") as f:
        for preset in results_tables.PRESETS:
            for algo in ("m3ddpg", "pso-m3ddpg"):
                for seed in (1, 2, 3):
                    evals = [stats(s, 0.3 + seed / 100) for s in results_tables.STRATEGIES]
                    f.write(json.dumps({"run": f"{preset}-{algo}-s{seed}", "preset": preset, "algorithm": algo,
                                        "seed": seed, "wall_s": 60.0 + seed, "env_steps": 1000 * seed,
                                        "evals": {"1000000": evals},
                                        "periodic": [{"env_steps": 500, "episodes": 100, "capture_rate": 0.2}]}) + "\n")
    return data


class ResultsTables(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name
        make_data(self.root)
        self.write("docs/training.md", "# T\n")
        self.write("docs/python.md", "# P\n")
        self.write("docs/defaults.md", "# D\n")
        self.write("docs/pso.md", "# S\n")
        self.write("README.md", "# R\n")

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, text):
        with open(os.path.join(self.root, name), "w") as f:
            f.write(text)

    def read(self, name):
        with open(os.path.join(self.root, name)) as f:
            return f.read()

    def run_script(self, *args):
        return subprocess.run([sys.executable, os.path.join(HERE, "results_tables.py"), "--root", self.root, *args],
                              capture_output=True, text=True)

    def test_a_table_renders_from_its_data_and_then_checks_clean(self):
        self.write("docs/results.md", "## Bound\n\n" + MARK.format("bound") + "\nold\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        text = self.read("docs/results.md")
        # The interceptor's straight capture (0.400 + 1/1000 for the second strategy) and
        # the M3DDPG mean over seeds 1-3 (0.32), computed by hand from make_data.
        self.assertIn("| paper-4v2 | straight | 0.600 / 0.550 | 7 / 9 of 1000 | 0.401 | 0.451 | 0.471 | 0.320 ± ", text)
        self.assertEqual(self.run_script("--check").returncode, 0)

    def test_an_edited_cell_fails_the_check(self):
        self.write("docs/results.md", MARK.format("planner") + "\n<!-- /table -->\n")
        self.run_script()
        self.write("docs/results.md", self.read("docs/results.md").replace("0.401", "0.402", 1))
        result = self.run_script("--check")
        self.assertEqual(result.returncode, 1)
        self.assertIn("a table differs", result.stderr)

    def test_the_swarm_transfer_table_sets_each_seed_beside_the_interceptor(self):
        data = os.path.join(self.root, "docs", "results", "data")
        base = {"reallocation": "local", "episodes": 10, "capture_rate": 0.5, "escape_rate": 0.5,
                "mean_steps_to_half": None, "half_caught_rate": 0.0, "mean_steps": 100.0, "wall_s": 1.0}
        with open(os.path.join(data, "swarm-baselines.jsonl"), "w") as f:
            for preset in ("swarm-16v8", "swarm-64v32"):
                f.write(json.dumps({**base, "preset": preset, "policy": "scripted", "capture_rate": 0.6}) + "\n")
        with open(os.path.join(data, "swarm-transfer.jsonl"), "w") as f:
            for seed, rate in ((1, 0.62), (2, 0.58)):
                f.write(json.dumps({"kind": "transfer", "seed": seed, "preset": "swarm-64v32", "capture_rate": rate,
                                    "escape_rate": 1 - rate, "train_wall_s": 100.0 + seed}) + "\n")
        self.write("docs/results.md", MARK.format("swarm-transfer") + "\n<!-- /table -->\n" +
                   MARK.format("swarm-python") + "\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        text = self.read("docs/results.md")
        # Mean 0.600, the worst seed 0.02 below the interceptor's 0.6; no Python data yet.
        self.assertIn("| swarm-16v8 | swarm-64v32 | 2 | 0.600 ± ", text)
        self.assertIn("| 0.620 / 0.580 | - | 0.600 | -0.020 | 0.400 | 101 - 102 |", text)
        self.assertIn("(not measured yet: `scripts/bench-python.sh --swarm`)", text)

    def test_report_seed_rows_win_and_carry_intervals_and_provenance(self):
        # The same bound table once the report seed's data is there: the baselines' rows on
        # seed 4000000 (each episode's captures: 1 of 2 evaders in every episode, so the
        # episodes' interval is 0.500 ± 0.000) and the runs' per-episode lines (run s catches
        # both evaders in the first s tenths of 10 episodes, 1 of 2 elsewhere) replace the
        # development seed's, and the table names its build and no development episodes.
        data = os.path.join(self.root, "docs", "results", "data")
        prov = {"commit": "f" * 40, "clean": True, "profile": "release", "features": ""}
        with open(os.path.join(data, "baselines.jsonl"), "a") as f:
            for preset in results_tables.PRESETS:
                for policy in ("scripted", "planner", "search"):
                    for s in results_tables.STRATEGIES:
                        row = dict(stats(s, 0.5), preset=preset, policy=policy, seed=4000000, evaders=2,
                                   episode_captures=[1] * 500, provenance=prov)
                        f.write(json.dumps(row) + "\n")
        with open(os.path.join(data, "bounds.jsonl"), "a") as f:
            for preset in results_tables.PRESETS:
                for s in ("straight", "curve"):
                    f.write(json.dumps({"preset": preset, "strategy": s, "bound": 0.7, "turn_aware": 0.65,
                                        "evaders": 1000, "seed": 4000000, "episodes": 500, "provenance": prov,
                                        "removed_by_exit_rule": 1, "removed_by_exit_rule_turn_aware": 2}) + "\n")
        main = os.path.join(data, "runs", "main.jsonl")
        with open(main) as f:
            runs = [json.loads(line) for line in f]
        for r in runs:
            captures = [2] * r["seed"] + [1] * (10 - r["seed"])
            r["evals"]["4000000"] = [dict(stats(s, sum(captures) / 20), evaders=2, episode_captures=captures)
                                     for s in results_tables.STRATEGIES]
            r["provenance"] = prov
        with open(main, "w") as f:
            f.write("".join(json.dumps(r) + "\n" for r in runs))
        self.write("docs/results.md", MARK.format("bound") + "\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        text = self.read("docs/results.md")
        # Seeds 1-3 catch 11, 12 and 13 of 20 evaders: mean 0.600.
        self.assertIn("| paper-4v2 | straight | 0.700 / 0.650 | 1 / 2 of 1000 | 0.500 ± 0.000 | 0.500 ± 0.000 | "
                      "0.500 ± 0.000 | 0.600 ± ", text)
        self.assertIn("Rows: commit ffffffffff (release).", text)
        self.assertNotIn("Development-seed", text)

    def test_development_seed_rows_are_marked(self):
        self.write("docs/results.md", MARK.format("planner") + "\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        self.assertIn("**Development-seed episodes** (seed 1000000", self.read("docs/results.md"))

    def test_rows_of_an_unclean_build_are_refused(self):
        data = os.path.join(self.root, "docs", "results", "data")
        with open(os.path.join(data, "bounds.jsonl"), "a") as f:
            for preset in results_tables.PRESETS:
                for s in ("straight", "curve"):
                    f.write(json.dumps({"preset": preset, "strategy": s, "bound": 0.7, "turn_aware": 0.65,
                                        "evaders": 1000, "seed": 4000000, "episodes": 500,
                                        "provenance": {"commit": "e" * 40, "clean": False, "profile": "release"},
                                        "removed_by_exit_rule": 1, "removed_by_exit_rule_turn_aware": 2}) + "\n")
        self.write("docs/results.md", MARK.format("bound") + "\n<!-- /table -->\n")
        result = self.run_script("--check")
        self.assertEqual(result.returncode, 1)
        self.assertIn("unclean build (commit eeeeeeeeee", result.stderr)

    def test_a_number_typed_in_any_doc_s_prose_must_be_a_rendered_one(self):
        # docs/design.md renders no table; its 0.777 is in none, its 0.401 is the bound table's
        # interceptor; the dated log may type anything.
        os.makedirs(os.path.join(self.root, "docs"), exist_ok=True)
        self.write("docs/results.md", "## Bound\n\n" + MARK.format("bound") + "\n<!-- /table -->\n")
        self.write("docs/design.md", "The interceptor catches 0.401; a typed 0.777.\n")
        self.write("docs/experiments.md", "On 2026-01-01 it caught 0.888.\n")
        self.run_script()
        result = self.run_script("--check")
        self.assertEqual(result.returncode, 1)
        self.assertIn("docs/design.md:1: 0.777 is typed in prose", result.stderr)
        self.assertNotIn("0.401 is typed", result.stderr)
        self.assertNotIn("0.888", result.stderr)

    def test_the_swarm_search_table_pairs_each_policy_with_the_planner(self):
        # By hand: the planner catches 1 of 2 evaders in each of 4 episodes (0.500 ± 0.000),
        # the search both (1.000, +0.500 ± 0.000 paired), at 10 ms a step against 2 ms: 5.0x.
        data = os.path.join(self.root, "docs", "results", "data")
        with open(os.path.join(data, "swarm-search.jsonl"), "w") as f:
            for policy, captures, ms in (("planner", 1, 2.0), ("belief-planner", 1, 2.5), ("search", 2, 10.0)):
                f.write(json.dumps({"preset": "swarm-64v32", "policy": policy, "episodes": 4, "evaders": 2,
                                    "episode_captures": [captures] * 4, "capture_rate": captures / 2,
                                    "escape_rate": 0.0, "ms_per_step": ms}) + "\n")
        self.write("docs/results.md", MARK.format("swarm-search") + "\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        text = self.read("docs/results.md")
        self.assertIn("| swarm-64v32 | search | 4 | 1.000 ± 0.000 | +0.500 ± 0.000 | 0.000 | 10.0 | 5.0x |", text)
        self.assertIn("| swarm-64v32 | planner | 4 | 0.500 ± 0.000 | - | 0.000 | 2.0 | 1.0x |", text)

    def test_unknown_and_unclosed_markers_fail(self):
        self.write("docs/results.md", MARK.format("no-such-table") + "\n<!-- /table -->\n")
        self.assertIn("no table called no-such-table", self.run_script("--check").stderr)
        self.write("docs/results.md", MARK.format("bound") + "\n| x |\n")
        self.assertIn("has no `<!-- /table -->` line", self.run_script("--check").stderr)

    def test_prose_of_the_tables_section_may_not_repeat_its_rates(self):
        doc = ("## Bound\n\n" + MARK.format("bound") + "\n<!-- /table -->\n\n"
               "The interceptor catches 0.401 of straight evaders.\n\n## Other\n\nSomething else caught 0.451.\n")
        self.write("docs/results.md", doc)
        self.run_script()
        result = self.run_script("--check")
        self.assertEqual(result.returncode, 1)
        self.assertIn("repeats 0.401 of table bound", result.stderr)
        self.assertNotIn("0.451", result.stderr, "another section's prose is not checked")

    def test_the_cross_play_groups_pairs_of_runs_by_algorithm(self):
        # Two MADDPG runs and the interceptor against the two runs' evaders and the flee evader.
        with open(os.path.join(self.root, "docs", "results", "data", "robustness.json"), "w") as f:
            json.dump({"rounds": 1000, "exploits": [], "leagues": {}, "crossplay": {
                "episodes": 500, "seed": 1000000,
                "pursuers": ["runs/robust/maddpg-s1", "runs/robust/maddpg-s2", "scripted"],
                "evaders": ["runs/robust/maddpg-s1", "runs/robust/maddpg-s2", "flee"],
                "caught": [[0.5, 0.7, 0.3], [0.6, 0.8, 0.35], [0.9, 0.85, 0.4]],
                "exit_episodes": [[0.0, 0.02, 0.0], [0.01, 0.0, 0.0], [0.04, 0.0, 0.01]]}}, f)
        self.write("docs/results.md", MARK.format("duel-crossplay") + "\n<!-- /table -->\n"
                   + MARK.format("duel-exits") + "\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        text = self.read("docs/results.md")
        # By hand: the interval is over per-run means, not the four cells: the MADDPG pursuer
        # runs average 0.6 (0.5, 0.7) and 0.7 (0.6, 0.8), mean 0.65, sample sd 0.0707, t(1) =
        # 12.706: 12.706 * 0.0707 / sqrt(2) = 0.635 (the cells taken as independent gave 0.205). The own
        # pairings are the diagonal, 0.5 and 0.8 (mean 0.65, sd 0.2121, t(1) = 12.706:
        # 1.906); a group of one cell shows no interval.
        self.assertIn("| MADDPG | 0.650 ± 0.635 | 0.325 ± 0.318 | 0.650 ± 1.906 |", text)
        self.assertIn("| scripted interceptor | 0.875 ± 0.318 | 0.400 |  |", text)
        # Exits: the most against any row is the interceptor's 0.04 on maddpg-s1; the
        # interceptor catches both runs (0.9, 0.85) more than the flee evader (0.4).
        self.assertIn("| MADDPG | 2 | 0.040 | 0.875 ± 0.318 | 0 |", text)
        self.assertIn("| scripted flee evader | 1 | 0.010 | 0.400 |  |", text)

    def test_worst_cases_and_their_paired_differences(self):
        def line(run, side, own, final):
            return {"run": f"runs/robust/{run}", "side": side, "score_against_own_opponent": own,
                    "final_score": final, "final_score_interval": 0.03, "rounds": 800, "stopped_by": "plateau",
                    "episodes": 1000}
        exploits = [line("maddpg-s1", "pursuers", 0.8, 0.6), line("maddpg-s2", "pursuers", 0.7, 0.75),
                    line("m3ddpg-s1", "pursuers", 0.9, 0.7), line("m3ddpg-s2", "pursuers", 0.6, 0.85)]
        with open(os.path.join(self.root, "docs", "results", "data", "robustness.json"), "w") as f:
            json.dump({"rounds": 1000, "crossplay": {}, "leagues": {}, "exploits": exploits}, f)
        self.write("docs/results.md", MARK.format("duel-worst") + "\n<!-- /table -->\n"
                   + MARK.format("duel-paired") + "\n<!-- /table -->\n")
        self.assertEqual(self.run_script().returncode, 0)
        text = self.read("docs/results.md")
        # By hand. MADDPG: own 0.8, 0.7 (mean 0.75, sd 0.0707, t(1) 12.706: 0.635), exploiter
        # 0.6, 0.75 (0.675 ± 0.953), worst found 0.6, 0.7 (0.65 ± 0.635).
        self.assertIn("| pursuers | MADDPG | 2 | 0.750 ± 0.635 | 0.675 ± 0.953 | 0.650 ± 0.635 | 0.030 | 800 - 800 (2 by the plateau rule) |", text)
        # Paired, M3DDPG - MADDPG: exploiter 0.1, 0.1 (+0.100 ± 0.000); worst found 0.1, -0.1
        # (mean 0, sd 0.1414: ± 1.270), so neither.
        self.assertIn("| pursuers | against the exploiter | M3DDPG - MADDPG | 2 | +0.100 ± 0.000 | M3DDPG |", text)
        self.assertIn("| pursuers | worst found | M3DDPG - MADDPG | 2 | +0.000 ± 1.271 | neither |", text)

    def test_half_widths_and_differences_are_not_rates(self):
        self.assertEqual(results_tables.table_numbers("| 0.383 ± 0.007 | -0.008 ± 0.007 | +0.028 |"), {"0.383"})


class SpeedRecordTest(unittest.TestCase):
    """The benchmarks write the committed data only when asked to (PURSUIT_RECORD=1)."""

    def test_the_data_folder_is_the_repository_s_only_when_recording(self):
        sys.path.insert(0, os.path.join(os.path.dirname(HERE), "scripts"))
        import speed_record

        saved = os.environ.pop("PURSUIT_RECORD", None)
        try:
            self.assertNotEqual(speed_record.data_dir(), speed_record.COMMITTED)
            self.assertTrue(os.path.isdir(speed_record.data_dir()))
            os.environ["PURSUIT_RECORD"] = "1"
            self.assertEqual(speed_record.data_dir(), speed_record.COMMITTED)
        finally:
            os.environ.pop("PURSUIT_RECORD", None)
            if saved is not None:
                os.environ["PURSUIT_RECORD"] = saved


if __name__ == "__main__":
    unittest.main()
