//! `pursuit train`, `eval --run` and `bench train` end to end on a tiny budget.

mod common;

use common::{pursuit, SMOKE};
use serde_json::Value;
use std::process::Output;

/// The last line of a successful run's output, as JSON.
fn ok(output: &Output) -> Value {
    let stdout = common::ok(output);
    serde_json::from_str(stdout.trim().lines().last().unwrap()).unwrap()
}

#[test]
fn train_writes_a_run_folder_that_eval_and_resume_use() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let done = ok(&pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "maddpg",
        "--seed",
        "2",
        "--episodes",
        "30",
        "--out",
        run_s,
    ]));
    assert_eq!(done["episodes"], 30);
    assert!(done["env_steps_per_s"].as_f64().unwrap() > 0.0 && done["wall_s"].as_f64().unwrap() > 0.0);
    for file in [
        "config.toml",
        "episodes.jsonl",
        "episodes.csv",
        "checkpoint/meta.json",
        "checkpoint/networks.safetensors",
    ] {
        assert!(run.join(file).exists(), "{file} missing");
    }
    let rows = std::fs::read_to_string(run.join("episodes.jsonl")).unwrap();
    assert_eq!(rows.lines().count(), 30);
    let first: Value = serde_json::from_str(rows.lines().next().unwrap()).unwrap();
    for key in [
        "episode",
        "env_steps",
        "mean_reward",
        "global_reward",
        "captures",
        "outcome",
        "weight_mean",
        "weight_var",
        "critic_loss",
        "actor_loss",
        "wall_s",
    ] {
        assert!(first.get(key).is_some(), "row lacks {key}");
    }

    let eval = ok(&pursuit(&[
        "eval",
        "--run",
        run_s,
        "--episodes",
        "10",
        "--strategy",
        "straight",
    ]));
    assert_eq!(
        (eval["episodes"].as_u64(), eval["strategy"].as_str()),
        (Some(10), Some("straight"))
    );

    let resumed = ok(&pursuit(&["train", "--resume", run_s, "--episodes", "40"]));
    assert_eq!(resumed["episodes"], 40);
    assert_eq!(
        std::fs::read_to_string(run.join("episodes.jsonl"))
            .unwrap()
            .lines()
            .count(),
        40
    );

    // Evaluating on a scenario of another shape is refused by name.
    let bad = pursuit(&[
        "eval",
        "--run",
        run_s,
        "--config",
        "configs/paper-4v2.toml",
        "--episodes",
        "2",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr)
        .contains("has 4 pursuers and 2 evaders; the run was trained with 1 and 1"));
    // The swarm's best member of a run without a swarm is refused as such.
    let bad = pursuit(&["eval", "--run", run_s, "--member", "best", "--episodes", "2"]);
    assert!(!bad.status.success());
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("needs a PSO-M3DDPG run; this is a maddpg run"),
        "{stderr}"
    );
}

#[test]
fn train_refuses_bad_requests_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let r = pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "dqn",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("invalid value 'dqn' for '--algo <ALGO>'"));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[train]\ngamma = 2.0\n").unwrap();
    let r = pursuit(&[
        "train",
        "--config",
        bad.to_str().unwrap(),
        "--algo",
        "m3ddpg",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("`train.gamma` = 2") && stderr.contains("bad.toml"),
        "{stderr}"
    );
    let r = pursuit(&["train", "--resume", dir.path().to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("holds no run yet"));
    let r = pursuit(&["eval", "--run", dir.path().to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("no checkpoint"));
}

#[test]
fn bench_train_prints_one_json_line() {
    let v = ok(&pursuit(&[
        "bench",
        "train",
        "--config",
        SMOKE,
        "--algo",
        "m3ddpg",
        "--updates",
        "3",
        "--threads",
        "1",
    ]));
    assert_eq!(
        (
            v["algo"].as_str(),
            v["agents"].as_u64(),
            v["batch"].as_u64(),
            v["threads"].as_u64()
        ),
        (Some("m3ddpg"), Some(1), Some(128), Some(1))
    );
    assert!(v["ms_per_update"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_train_all_shapes_prints_every_network_layout() {
    let out = pursuit(&[
        "bench",
        "train",
        "--config",
        SMOKE,
        "--algo",
        "m3ddpg",
        "--updates",
        "2",
        "--threads",
        "1",
        "--all-shapes",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let shapes: Vec<(bool, String)> = lines
        .iter()
        .map(|v| {
            (
                v["share_networks"].as_bool().unwrap(),
                v["critic_input"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(shapes.len(), 4, "{shapes:?}");
    for share in [true, false] {
        for input in ["own", "global"] {
            assert!(shapes.contains(&(share, input.to_string())), "{shapes:?}");
        }
    }
    assert!(lines.iter().all(|v| v["ms_per_update"].as_f64().unwrap() > 0.0));
}

#[test]
fn reproduce_trains_every_algorithm_renders_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("repro");
    let r = pursuit(&[
        "reproduce",
        "--preset",
        "paper-2v2",
        "--seeds",
        "1",
        "--rounds",
        "10",
        "--episodes",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // Ten rounds of paper-2v2 stay inside its 2000 warm-up steps: the command says so.
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("no learner took an update") && stderr.contains("train.warmup_steps = 2000"),
        "{stderr}"
    );
    for algo in ["maddpg", "m3ddpg", "pso-m3ddpg"] {
        assert!(
            out.join(format!("runs/{algo}-s1/checkpoint/meta.json")).exists(),
            "{algo} run missing"
        );
    }
    for strategy in ["straight", "curve", "intelligent", "mix"] {
        assert!(
            out.join(format!("trajectories/{strategy}/episode-0.png"))
                .exists(),
            "{strategy} picture missing"
        );
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for needle in [
        "maddpg (seed 1",
        "m3ddpg (seed 1",
        "pso-m3ddpg (seed 1",
        "scripted",
        "random",
        "pursuit reproduce --preset paper-2v2",
    ] {
        assert!(html.contains(needle), "report lacks {needle:?}");
    }
    let bad = pursuit(&[
        "reproduce",
        "--preset",
        "paper-9v9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("invalid value 'paper-9v9' for '--preset <PRESET>'")
    );
    // The same folder with another preset is refused, naming the first differing key, and
    // nothing in it changes.
    let before = std::fs::read_to_string(out.join("runs/maddpg-s1/episodes.jsonl")).unwrap();
    let other = pursuit(&[
        "reproduce",
        "--preset",
        "paper-4v2",
        "--seeds",
        "1",
        "--rounds",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!other.status.success());
    let msg = String::from_utf8_lossy(&other.stderr);
    assert!(
        msg.contains("holds a run of another config (`pursuers.count` differs"),
        "{msg}"
    );
    assert_eq!(
        before,
        std::fs::read_to_string(out.join("runs/maddpg-s1/episodes.jsonl")).unwrap()
    );
}

#[test]
fn ctrl_c_stops_evaluation_within_two_seconds() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args([
            "eval",
            "--config",
            "configs/paper-4v2.toml",
            "--policy",
            "scripted",
            "--episodes",
            "100000000",
        ])
        .current_dir(common::repo_root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(
            sent.elapsed() < Duration::from_secs(2),
            "still evaluating 2 s after Ctrl-C"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(status.code(), Some(130), "Ctrl-C's exit status");
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert!(
        stderr.contains("interrupted by Ctrl-C during evaluation"),
        "{stderr}"
    );
}

#[test]
fn bench_train_times_both_backends_on_the_cpu() {
    let out = pursuit(&[
        "bench",
        "train",
        "--config",
        SMOKE,
        "--updates",
        "2",
        "--threads",
        "1",
        "--backend",
        "both",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let backends: Vec<&str> = lines.iter().map(|v| v["backend"].as_str().unwrap()).collect();
    assert_eq!(backends, ["native", "candle"]);
    assert!(lines.iter().all(|v| v["device"] == "cpu"));
}

#[cfg(not(feature = "cuda"))]
#[test]
fn a_cuda_device_without_cuda_support_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let out = pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "m3ddpg",
        "--out",
        run.to_str().unwrap(),
        "--device",
        "cuda",
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--device cuda") && stderr.contains("--features cuda"),
        "{stderr}"
    );
    assert!(!run.exists(), "nothing may be written for a refused device");
    let out = pursuit(&["bench", "train", "--config", SMOKE, "--device", "tpu"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected cpu, cuda or cuda:N"));
}

#[test]
fn value_check_prints_the_critic_against_the_returns_and_refuses_a_missing_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    ok(&pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "m3ddpg",
        "--seed",
        "1",
        "--episodes",
        "10",
        "--out",
        run_s,
    ]));
    let check = ok(&pursuit(&[
        "value-check",
        "--run",
        run_s,
        "--episodes",
        "3",
        "--strategy",
        "straight",
    ]));
    for key in ["rows", "mean_q", "mean_return", "rmse", "correlation", "by_step"] {
        assert!(check.get(key).is_some(), "value-check line lacks {key}: {check}");
    }
    assert_eq!(check["episodes"], 3);
    let missing = dir.path().join("nothing");
    let refused = pursuit(&["value-check", "--run", missing.to_str().unwrap()]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("nothing"));
}

#[test]
fn a_preset_that_names_mappo_trains_without_algo_and_eval_plot_resume_read_it() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("mappo.toml");
    let smoke = std::fs::read_to_string(common::repo_root().join(SMOKE)).unwrap();
    std::fs::write(
        &preset,
        smoke.replace(
            "[train]",
            "[train]\nalgorithm = \"mappo\"\neval_every = 20\neval_episodes = 5",
        ) + "\n[mappo]\nenvs = 4\nrollout_steps = 8\n",
    )
    .unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let args = |episodes: &'static str| {
        vec![
            "train",
            "--config",
            preset.to_str().unwrap(),
            "--episodes",
            episodes,
            "--out",
            run_s,
        ]
    };
    let done = ok(&pursuit(&args("40")));
    assert_eq!(done["episodes"], 40);
    let identity = std::fs::read_to_string(run.join("run.json")).unwrap();
    assert!(identity.contains("\"mappo\""), "{identity}");
    let eval = ok(&pursuit(&["eval", "--run", run_s, "--episodes", "5"]));
    assert!(eval["capture_rate"].as_f64().is_some());
    let resumed = ok(&pursuit(&["train", "--resume", run_s, "--episodes", "60"]));
    assert_eq!(resumed["episodes"], 60);
    let figs = dir.path().join("figs");
    common::ok(&pursuit(&[
        "plot",
        "--run",
        run_s,
        "--out",
        figs.to_str().unwrap(),
        "--reference",
        "interceptor=0.5",
    ]));
    assert!(figs.join("eval_capture_rate_vs_wall_s.svg").exists());

    // Without train.algorithm and without --algo: refused, naming both.
    let r = pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--out",
        dir.path().join("other").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && stderr.contains("train.algorithm") && stderr.contains("--algo"),
        "{stderr}"
    );
    // A reference line that is not a rate.
    let r = pursuit(&[
        "plot",
        "--run",
        run_s,
        "--out",
        figs.to_str().unwrap(),
        "--reference",
        "x=2",
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("--reference `x=2`") && stderr.contains("[0, 1]"),
        "{stderr}"
    );
    // MAPPO's networks are the CPU MLP.
    let r = pursuit(&["train", "--resume", run_s, "--episodes", "80", "--device", "cuda"]);
    assert!(!r.status.success());
}

#[test]
fn a_resume_continues_to_the_total_the_run_was_started_with() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let rows = || {
        std::fs::read_to_string(run.join("episodes.jsonl"))
            .unwrap()
            .lines()
            .count()
    };
    ok(&pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "maddpg",
        "--episodes",
        "4",
        "--out",
        run_s,
        "--set",
        "train.warmup_steps=50",
    ]));
    assert_eq!(rows(), 4);
    let config = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(
        config.contains("episodes = 4"),
        "the total is the run's own: {config}"
    );
    // The preset says 300: the resume keeps to the run's 4.
    common::ok(&pursuit(&["train", "--resume", run_s]));
    assert_eq!(rows(), 4, "a finished run trains no further");
    common::ok(&pursuit(&["train", "--resume", run_s, "--episodes", "6"]));
    assert_eq!(
        rows(),
        6,
        "--episodes with --resume sets a new total for that call"
    );
}

#[test]
fn ctrl_c_stops_a_run_with_130_after_its_checkpoint() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args([
            "train",
            "--config",
            SMOKE,
            "--algo",
            "maddpg",
            "--episodes",
            "100000",
            "--out",
            run.to_str().unwrap(),
            "--set",
            "train.warmup_steps=50",
            "--set",
            "train.checkpoint_every=5",
        ])
        .current_dir(common::repo_root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !run.join("checkpoint/meta.json").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no checkpoint after a minute"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(child.wait().unwrap().code(), Some(130), "Ctrl-C's exit status");
    let stopped = std::fs::read_to_string(run.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .count();
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/meta.json")).unwrap()).unwrap();
    assert_eq!(
        meta["episode"].as_u64().unwrap() as usize,
        stopped,
        "the checkpoint is of the last episode"
    );
}

#[test]
fn a_clone_started_run_says_it_clones_and_counts_the_clone_apart_from_the_rate() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let out = pursuit(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        "maddpg",
        "--episodes",
        "3",
        "--out",
        run.to_str().unwrap(),
        "--set",
        "train.actor_init=clone-interceptor",
        "--set",
        "train.clone_rounds=1",
        "--set",
        "train.warmup_steps=50",
    ]);
    let line = ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cloning the teacher into the actor first"),
        "{stderr}"
    );
    assert!(
        stderr.contains("before this call's steps") && stderr.contains("while stepping"),
        "{stderr}"
    );
    let wall = line["wall_s"].as_f64().unwrap();
    let before = line["before_s"].as_f64().unwrap();
    assert!(before > 0.0 && before <= wall, "{line}");
}
