//! The `pursuit` binary end to end: trajectory format, determinism, evaluation lines,
//! benchmark lines and clear refusals that leave earlier output untouched.

use serde_json::Value;
mod common;

use common::{ok, pursuit};
use std::path::Path;

fn lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect()
}

#[test]
fn rollout_writes_the_trajectory_format() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.jsonl");
    let out_s = out.to_str().unwrap();
    ok(&pursuit(&[
        "rollout",
        "--config",
        "configs/paper-4v2-inward.toml",
        "--policy",
        "scripted",
        "--seed",
        "3",
        "--episodes",
        "4",
        "--out",
        out_s,
    ]));
    let records = lines(&out);
    let mut episodes = 0;
    let mut i = 0;
    let mut saw_capture = false;
    while i < records.len() {
        let header = &records[i];
        assert_eq!(header["kind"], "header");
        assert_eq!(header["version"], 1);
        assert_eq!(header["episode"], episodes);
        assert_eq!(header["allocation_rule"], "rotation-invariant");
        for key in [
            "seed",
            "dt",
            "width",
            "height",
            "capture_radius",
            "detection_radius",
            "comm_range",
            "max_steps",
        ] {
            assert!(header[key].is_number(), "header lacks {key}");
        }
        let pursuers = header["pursuers"].as_array().unwrap();
        let evaders = header["evaders"].as_array().unwrap();
        assert_eq!((pursuers.len(), evaders.len()), (4, 2));
        assert_eq!(pursuers[0]["speed_range"], serde_json::json!([1.0, 2.5]));
        assert!(pursuers
            .iter()
            .all(|p| p["target"].as_str().unwrap().starts_with('e') && p["team"].is_boolean()));
        assert!(evaders
            .iter()
            .all(|e| ["straight", "curve", "intelligent"].contains(&e["strategy"].as_str().unwrap())));
        let advantage = header["advantage"].as_array().unwrap();
        assert_eq!(advantage.len(), 4);
        assert!(advantage.iter().all(|row| row.as_array().unwrap().len() == 2));

        let initial = &records[i + 1];
        assert_eq!(
            (initial["kind"].as_str(), initial["t"].as_u64()),
            (Some("step"), Some(0))
        );
        assert!(initial["agents"][0].get("a_v").is_none() && initial.get("rewards").is_none());
        let mut t = 0;
        let mut k = i + 2;
        while records[k]["kind"] == "step" {
            t += 1;
            let step = &records[k];
            assert_eq!(step["t"], t);
            let agents = step["agents"].as_array().unwrap();
            let ids: Vec<&str> = agents.iter().map(|a| a["id"].as_str().unwrap()).collect();
            assert_eq!(
                ids,
                ["p0", "p1", "p2", "p3", "e0", "e1"],
                "every agent in every step"
            );
            for a in agents {
                assert!(a["a_v"].as_f64().unwrap().abs() <= 1.0);
                assert!(a["a_alpha"].as_f64().unwrap().abs() <= std::f64::consts::PI / 6.0 + 1e-12);
            }
            assert_eq!(step["rewards"].as_object().unwrap().len(), 4);
            for captured in step["captured"].as_array().unwrap() {
                saw_capture = true;
                let a = agents.iter().find(|a| a["id"] == *captured).unwrap();
                assert_eq!(a["active"], false);
            }
            assert!(step["out_of_bounds"].is_array());
            k += 1;
        }
        let end = &records[k];
        assert_eq!(end["kind"], "end");
        assert_eq!(end["episode"], episodes);
        assert_eq!(end["steps"], t);
        assert!(["success", "failure", "truncated"].contains(&end["outcome"].as_str().unwrap()));
        episodes += 1;
        i = k + 1;
    }
    assert_eq!(episodes, 4);
    assert!(
        saw_capture,
        "the scripted interceptor should capture something in 4 inward episodes"
    );
}

#[test]
fn rollout_is_reproducible_from_its_seed() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        ok(&pursuit(&[
            "rollout",
            "--config",
            "configs/paper-2v2.toml",
            "--policy",
            "random",
            "--seed",
            seed,
            "--episodes",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]));
        std::fs::read(out).unwrap()
    };
    assert_eq!(run("a.jsonl", "5"), run("b.jsonl", "5"));
    assert_ne!(run("a.jsonl", "5"), run("c.jsonl", "6"));
}

#[test]
fn eval_prints_rates_and_scripted_beats_random() {
    let eval = |policy: &str| -> Value {
        let out = ok(&pursuit(&[
            "eval",
            "--config",
            "configs/paper-4v2-inward.toml",
            "--policy",
            policy,
            "--strategy",
            "straight",
            "--episodes",
            "100",
            "--seed",
            "1",
        ]));
        serde_json::from_str(out.trim()).unwrap()
    };
    let (scripted, random) = (eval("scripted"), eval("random"));
    for key in [
        "episodes",
        "strategy",
        "capture_rate",
        "success_rate",
        "failure_rate",
        "truncated_rate",
        "mean_steps_to_success",
        "collisions_per_episode",
    ] {
        assert!(scripted.get(key).is_some(), "eval line lacks {key}");
    }
    assert_eq!(scripted["episodes"], 100);
    assert_eq!(scripted["strategy"], "straight");
    let rate = |v: &Value, k: &str| v[k].as_f64().unwrap();
    let total =
        rate(&scripted, "success_rate") + rate(&scripted, "failure_rate") + rate(&scripted, "truncated_rate");
    assert!((total - 1.0).abs() < 1e-9);
    assert!(rate(&scripted, "success_rate") > 0.3, "scripted: {scripted}");
    assert!(
        rate(&scripted, "capture_rate") > rate(&random, "capture_rate") + 0.2,
        "{scripted} vs {random}"
    );
    // Against straight evaders, choosing the evader about to leave pays (0.715 against 0.63
    // on these episodes; 0.689 against 0.622 on 500 fresh ones, docs/experiments.md).
    let aware = eval("scripted-exit-aware");
    assert!(
        rate(&aware, "capture_rate") > rate(&scripted, "capture_rate") + 0.04,
        "{aware} vs {scripted}"
    );
}

#[test]
fn bench_env_prints_one_json_line() {
    let out = ok(&pursuit(&[
        "bench",
        "env",
        "--config",
        "configs/paper-4v2.toml",
        "--envs",
        "64",
        "--steps",
        "20",
        "--threads",
        "2",
    ]));
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(
        (v["envs"].as_u64(), v["steps"].as_u64(), v["threads"].as_u64()),
        (Some(64), Some(20), Some(2))
    );
    let env_rate = v["env_steps_per_s"].as_f64().unwrap();
    assert!(env_rate > 0.0);
    assert!((v["agent_steps_per_s"].as_f64().unwrap() - 6.0 * env_rate).abs() < 1e-6 * env_rate);

    let out = ok(&pursuit(&[
        "bench",
        "env",
        "--config",
        "configs/paper-4v2.toml",
        "--scaling",
        "--sizes",
        "2v1,8v4",
        "--threads",
        "1",
    ]));
    let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(
        (lines[0]["size"].as_str(), lines[0]["envs"].as_u64()),
        (Some("2v1"), Some(2048))
    );
    assert_eq!(
        (lines[1]["size"].as_str(), lines[1]["envs"].as_u64()),
        (Some("8v4"), Some(512))
    );
    assert_eq!(lines[0]["per_agent_cost_vs_first"].as_f64(), Some(1.0));
    let ratio =
        lines[0]["agent_steps_per_s"].as_f64().unwrap() / lines[1]["agent_steps_per_s"].as_f64().unwrap();
    assert!((lines[1]["per_agent_cost_vs_first"].as_f64().unwrap() - ratio).abs() < 1e-9 * ratio);
    let bad = pursuit(&[
        "bench",
        "env",
        "--config",
        "configs/paper-4v2.toml",
        "--scaling",
        "--sizes",
        "4x2",
    ]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`4x2` is not NvM"));
    let bad = pursuit(&[
        "bench",
        "env",
        "--config",
        "configs/paper-4v2.toml",
        "--scaling",
        "--sizes",
        "2v4",
    ]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`pursuers.count` = 2"));
}

#[test]
fn bad_input_is_refused_by_name_and_earlier_output_survives() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.jsonl");
    std::fs::write(&out, "precious\n").unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[episode]\ndt = -1.0\n").unwrap();
    let result = pursuit(&[
        "rollout",
        "--config",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("`episode.dt` = -1") && stderr.contains("bad.toml"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious\n");

    std::fs::write(&bad, "[episode]\nstep_limit = 10\n").unwrap();
    let result = pursuit(&["eval", "--config", bad.to_str().unwrap(), "--policy", "scripted"]);
    assert!(String::from_utf8_lossy(&result.stderr).contains("step_limit"));

    let result = pursuit(&[
        "rollout",
        "--config",
        "configs/paper-2v2.toml",
        "--policy",
        "clever",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        String::from_utf8_lossy(&result.stderr).contains("invalid value 'clever' for '--policy <POLICY>'")
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious\n");

    let result = pursuit(&[
        "eval",
        "--config",
        "configs/paper-2v2.toml",
        "--policy",
        "scripted",
        "--strategy",
        "zigzag",
    ]);
    assert!(String::from_utf8_lossy(&result.stderr)
        .contains("invalid value 'zigzag' for '--strategy <STRATEGY>'"));
    let result = pursuit(&[
        "bench",
        "env",
        "--config",
        "configs/paper-2v2.toml",
        "--envs",
        "0",
    ]);
    assert!(String::from_utf8_lossy(&result.stderr).contains("--envs must be at least 1, got 0"));
    let no_partial = std::fs::read_dir(dir.path())
        .unwrap()
        .all(|e| !e.unwrap().file_name().to_string_lossy().ends_with(".partial"));
    assert!(no_partial, "no partial files left behind");
}

#[test]
fn clone_evaluates_beside_the_teacher_it_was_given() {
    for teacher in ["scripted-exit-aware", "planner"] {
        let out = ok(&pursuit(&[
            "clone",
            "--config",
            "configs/paper-2v2.toml",
            "--teacher",
            teacher,
            "--rounds",
            "1",
            "--episodes-per-round",
            "20",
            "--epochs",
            "1",
            "--eval-episodes",
            "20",
        ]));
        let policies: std::collections::BTreeSet<String> = out
            .lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap())
            .filter(|r| r["kind"] == "eval")
            .map(|r| r["policy"].as_str().unwrap().to_string())
            .collect();
        assert_eq!(policies, ["clone", teacher].map(String::from).into());
    }
}

#[test]
fn clone_flies_close_to_its_teacher_and_refuses_its_own_seeds() {
    let out = ok(&pursuit(&[
        "clone",
        "--config",
        "configs/paper-4v2.toml",
        "--rounds",
        "2",
        "--episodes-per-round",
        "60",
        "--epochs",
        "6",
        "--eval-episodes",
        "100",
    ]));
    let rows: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(rows.iter().filter(|r| r["kind"] == "round").count(), 2);
    let capture = |policy: &str| {
        rows.iter()
            .find(|r| r["kind"] == "eval" && r["policy"] == policy && r["stats"]["strategy"] == "mix")
            .unwrap()["stats"]["capture_rate"]
            .as_f64()
            .unwrap()
    };
    let (clone, scripted) = (capture("clone"), capture("scripted"));
    // Random pursuers capture about 0.1 of mixed evaders on this preset.
    assert!(
        clone > 0.7 * scripted && clone > 0.2,
        "clone {clone} vs scripted {scripted}"
    );

    let refused = pursuit(&[
        "clone",
        "--config",
        "configs/paper-4v2.toml",
        "--seed",
        "5",
        "--eval-seed",
        "5",
    ]);
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("--eval-seed 5"), "{stderr}");
    for (flag, value) in [("--rounds", "0"), ("--lr", "nan")] {
        let refused = pursuit(&["clone", "--config", "configs/paper-4v2.toml", flag, value]);
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert!(
            !refused.status.success() && stderr.contains(flag),
            "{flag}: {stderr}"
        );
    }
}

#[test]
fn rollout_applies_set_overrides_and_refuses_bad_ones_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.jsonl");
    let out_s = out.to_str().unwrap();
    ok(&pursuit(&[
        "rollout",
        "--config",
        "configs/paper-4v2.toml",
        "--set",
        "pursuers.count=6",
        "--set",
        "field.width=700",
        "--episodes",
        "1",
        "--out",
        out_s,
    ]));
    let header = &lines(&out)[0];
    assert_eq!(header["pursuers"].as_array().unwrap().len(), 6);
    assert_eq!(header["width"], 700.0);
    let kept = std::fs::read_to_string(&out).unwrap();
    let bad = pursuit(&[
        "rollout",
        "--config",
        "configs/paper-4v2.toml",
        "--set",
        "pursuers.count=1",
        "--out",
        out_s,
    ]);
    assert!(!bad.status.success());
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("`pursuers.count` = 1") && stderr.contains("--set"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), kept);
}

#[test]
fn eval_all_prints_and_writes_one_line_per_strategy_with_the_returns_of_its_episodes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eval.jsonl");
    let base = [
        "eval",
        "--config",
        "configs/paper-4v2.toml",
        "--policy",
        "scripted",
        "--episodes",
        "6",
    ];
    let printed = ok(&pursuit(
        &[
            &base[..],
            &["--strategy", "all", "--seed", "4", "--out", out.to_str().unwrap()],
        ]
        .concat(),
    ));
    let printed: Vec<Value> = printed
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let names: Vec<&str> = printed.iter().map(|r| r["strategy"].as_str().unwrap()).collect();
    assert_eq!(names, ["straight", "curve", "intelligent", "mix"]);
    assert_eq!(lines(&out), printed, "the file holds exactly the printed lines");

    // The same curve episodes, one strategy at a time, with their trajectories: the line's
    // returns are the trajectory file's rewards summed (and discounted by the preset's 0.98).
    let traj = dir.path().join("t.jsonl");
    let one = ok(&pursuit(
        &[
            &base[..],
            &[
                "--strategy",
                "curve",
                "--seed",
                "4",
                "--trajectories",
                traj.to_str().unwrap(),
            ],
        ]
        .concat(),
    ));
    let one: Value = serde_json::from_str(one.trim()).unwrap();
    assert_eq!(one, printed[1]);
    let (mut plain, mut discounted, mut steps, mut t, mut episodes) = (0.0, 0.0, 0.0, 0, 0);
    for record in lines(&traj) {
        match record["kind"].as_str().unwrap() {
            "header" => t = 0,
            "step" if record.get("rewards").is_some_and(|r| !r.is_null()) => {
                let r: f64 = record["rewards"]
                    .as_object()
                    .unwrap()
                    .values()
                    .map(|v| v.as_f64().unwrap())
                    .sum();
                plain += r;
                discounted += 0.98f64.powi(t) * r;
                t += 1;
            }
            "end" => {
                steps += record["steps"].as_f64().unwrap();
                episodes += 1;
            }
            _ => {}
        }
    }
    let k = episodes as f64;
    assert_eq!(episodes, 6);
    assert_eq!(one["gamma"], 0.98);
    assert_eq!(one["mean_steps"].as_f64().unwrap(), steps / k);
    // The file's rewards are f32, the line sums the env's f64 terms.
    for (key, want) in [
        ("mean_return", plain / k),
        ("mean_discounted_return", discounted / k),
    ] {
        let got = one[key].as_f64().unwrap();
        assert!(
            (got - want).abs() < 1e-3 * want.abs().max(1.0),
            "{key}: {got} against {want}"
        );
    }

    let both = pursuit(
        &[
            &base[..],
            &["--strategy", "all", "--trajectories", traj.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(!both.status.success());
    assert!(String::from_utf8_lossy(&both.stderr).contains("--strategy all"));
}

#[test]
fn bound_prints_one_line_at_or_above_what_the_interceptor_captures() {
    let bound = ok(&pursuit(&[
        "bound",
        "--config",
        "configs/paper-4v2.toml",
        "--strategy",
        "straight",
        "--episodes",
        "60",
        "--seed",
        "3",
    ]));
    let bound: Value = serde_json::from_str(bound.trim()).unwrap();
    assert_eq!(
        (bound["episodes"].as_u64(), bound["evaders"].as_u64()),
        (Some(60), Some(120))
    );
    let eval = ok(&pursuit(&[
        "eval",
        "--config",
        "configs/paper-4v2.toml",
        "--policy",
        "scripted",
        "--strategy",
        "straight",
        "--episodes",
        "60",
        "--seed",
        "3",
    ]));
    let eval: Value = serde_json::from_str(eval.trim()).unwrap();
    let (b, t, c) = (
        bound["bound"].as_f64().unwrap(),
        bound["turn_aware_estimate"].as_f64().unwrap(),
        eval["capture_rate"].as_f64().unwrap(),
    );
    assert!(
        c <= t && t <= b && b < 1.0,
        "capture {c}, turn-aware {t}, bound {b}"
    );
    let refused = pursuit(&[
        "bound",
        "--config",
        "configs/paper-4v2.toml",
        "--strategy",
        "intelligent",
    ]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("invalid value 'intelligent'"));
}

#[test]
fn outputs_go_into_missing_folders_and_a_file_in_the_way_is_refused_first() {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("new/sub/t.jsonl");
    let out = pursuit(&[
        "rollout",
        "--config",
        "configs/duel-4v2.toml",
        "--policy",
        "scripted",
        "--episodes",
        "1",
        "--out",
        traj.to_str().unwrap(),
    ]);
    ok(&out);
    assert!(traj.is_file(), "the rollout made its folder");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("plays the") && stderr.contains("one-sided game"),
        "{stderr}"
    );
    let eval_out = dir.path().join("x/y/eval.jsonl");
    ok(&pursuit(&[
        "eval",
        "--config",
        "configs/paper-4v2.toml",
        "--policy",
        "random",
        "--episodes",
        "2",
        "--out",
        eval_out.to_str().unwrap(),
    ]));
    assert!(eval_out.is_file(), "eval made its folder");
    std::fs::write(dir.path().join("file"), "x").unwrap();
    let blocked = dir.path().join("file/eval.jsonl");
    let start = std::time::Instant::now();
    let refused = pursuit(&[
        "eval",
        "--config",
        "configs/paper-4v2.toml",
        "--policy",
        "search",
        "--episodes",
        "100000",
        "--out",
        blocked.to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    assert!(
        start.elapsed() < std::time::Duration::from_secs(20),
        "refused only after the work"
    );
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("file"),
        "{:?}",
        refused
    );
}

#[test]
fn bench_s_help_lists_only_what_it_does() {
    let help = ok(&pursuit(&["bench", "train", "--help"]));
    let algo = help
        .lines()
        .skip_while(|l| !l.contains("--algo"))
        .take(4)
        .collect::<String>();
    assert!(algo.contains("pso-m3ddpg") && !algo.contains("mappo"), "{algo}");
    let refused = pursuit(&[
        "bench",
        "train",
        "--config",
        "configs/paper-4v2.toml",
        "--algo",
        "mappo",
    ]);
    assert!(!refused.status.success());
    let scaling = pursuit(&[
        "bench",
        "env",
        "--config",
        "configs/paper-4v2.toml",
        "--scaling",
        "--steps",
        "5",
    ]);
    assert!(
        !scaling.status.success(),
        "--steps with --scaling is refused, not ignored"
    );
    assert!(String::from_utf8_lossy(&scaling.stderr).contains("cannot be used with"));
    let report = ok(&pursuit(&["report", "--help"]));
    assert!(report.contains("report.figures/"), "{report}");
}

#[test]
fn a_run_flown_on_another_config_discounts_as_that_config_s_baselines_do() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    ok(&pursuit(&[
        "train",
        "--config",
        common::SMOKE,
        "--algo",
        "maddpg",
        "--episodes",
        "3",
        "--out",
        run.to_str().unwrap(),
        "--set",
        "train.warmup_steps=50",
    ]));
    let text = std::fs::read_to_string(common::repo_root().join(common::SMOKE)).unwrap();
    let other = dir.path().join("other.toml");
    std::fs::write(&other, text.replace("[train]\n", "[train]\ngamma = 0.9\n")).unwrap();
    let line =
        |args: &[&str]| -> serde_json::Value { serde_json::from_str(ok(&pursuit(args)).trim()).unwrap() };
    let flown = line(&[
        "eval",
        "--run",
        run.to_str().unwrap(),
        "--config",
        other.to_str().unwrap(),
        "--episodes",
        "2",
    ]);
    let baseline = line(&[
        "eval",
        "--config",
        other.to_str().unwrap(),
        "--policy",
        "scripted",
        "--episodes",
        "2",
    ]);
    assert_eq!(flown["gamma"], 0.9, "{flown}");
    assert_eq!(flown["gamma"], baseline["gamma"]);
    let own = line(&["eval", "--run", run.to_str().unwrap(), "--episodes", "2"]);
    assert_ne!(own["gamma"], 0.9, "on its own config a run keeps its own gamma");
}
