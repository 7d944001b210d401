//! One policy for every team size, end to end on a tiny budget: configs/swarm-16v8.toml's
//! learner (its own [train], cut short) trained on 16 vs 8 flies 64 vs 32 with
//! `eval --run R --config configs/swarm-64v32.toml`, near the interceptor and far above random
//! on the same episodes; an observation of another width is refused by name.

mod common;

use common::{ok, pursuit};
use serde_json::Value;

fn last_json(stdout: &str) -> Value {
    serde_json::from_str(stdout.trim().lines().last().unwrap()).unwrap()
}

fn captured(args: &[&str]) -> f64 {
    last_json(&ok(&pursuit(args)))["capture_rate"].as_f64().unwrap()
}

#[test]
fn a_16v8_run_flies_64v32_without_retraining() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    ok(&pursuit(&[
        "train",
        "--config",
        "configs/swarm-16v8.toml",
        "--seed",
        "3",
        "--out",
        run_s,
        "--episodes",
        "32",
        "--set",
        "train.clone_rounds=2",
        "--set",
        "train.clone_episodes_per_round=8",
        "--set",
        "mappo.envs=8",
    ]));
    let on = |config: &str, who: &[&str]| {
        let mut args = vec![
            "eval",
            "--config",
            config,
            "--strategy",
            "mix",
            "--episodes",
            "6",
            "--seed",
            "1000000",
        ];
        args.extend_from_slice(who);
        captured(&args)
    };
    let learner = on(
        "configs/swarm-64v32.toml",
        &["--run", run_s, "--checkpoint", "last"],
    );
    let interceptor = on("configs/swarm-64v32.toml", &["--policy", "scripted"]);
    let random = on("configs/swarm-64v32.toml", &["--policy", "random"]);
    // The clone flies the interceptor's way at four times the team: within 0.1 of it (on
    // 6 x 32 evaders), and well above random (which catches half: under the swarm rules
    // wandering pursuers meet evaders too).
    assert!(
        learner >= interceptor - 0.1 && learner > random + 0.15,
        "learner {learner}, interceptor {interceptor}, random {random}"
    );
    // A preset whose observation has another width is refused with both widths.
    let text = std::fs::read_to_string(common::repo_root().join("configs/swarm-64v32.toml")).unwrap();
    let wider = dir.path().join("wider.toml");
    std::fs::write(&wider, text.replace("evader_slots = 2 ", "evader_slots = 3 ")).unwrap();
    let bad = pursuit(&[
        "eval",
        "--run",
        run_s,
        "--config",
        wider.to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    assert!(!bad.status.success());
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("44 numbers and the run's actor reads 38"),
        "{stderr}"
    );
}
