//! Run folders survive SIGKILL: a real `pursuit train` is killed at random moments (after its
//! first checkpoint, and once right after it started) and resumed each time until it
//! finishes. The finished run must hold every episode exactly once, in order, in both logs,
//! a loadable checkpoint, and a folder that `eval`, `plot` and `report` read.

mod common;

use common::{logged_episodes, ok, pursuit, repo_root};
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const EPISODES: u64 = 150;

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .current_dir(repo_root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("pursuit starts")
}

/// Waits for `child` up to `limit`; true when it exited on its own (successfully).
fn wait_or_kill(child: &mut Child, limit: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            if !status.success() {
                let mut stderr = String::new();
                if let Some(mut pipe) = child.stderr.take() {
                    use std::io::Read;
                    let _ = pipe.read_to_string(&mut stderr);
                }
                panic!("pursuit train failed: {status}: {stderr}");
            }
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    false
}

fn kill_and_resume_until_done(algo: &str, seed: u64, extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    // In the config, so that every resume aims at the same total.
    let episodes = format!("train.episodes={EPISODES}");
    let mut first = vec![
        "train",
        "--config",
        "configs/paper-4v2.toml",
        "--algo",
        algo,
        "--seed",
        "3",
        "--out",
        run_s,
        "--set",
        &episodes,
        "--set",
        "train.checkpoint_every=4",
        "--set",
        "train.warmup_steps=200",
        "--set",
        "train.eval_every=16",
        "--set",
        "train.eval_episodes=3",
        "--set",
        "pso.population=3",
        "--set",
        "train.checkpoint_keep=2",
    ];
    first.extend_from_slice(extra);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let checkpoint = run.join("checkpoint").join("meta.json");
    // Killed as soon as its folder exists: most likely no checkpoint yet, which
    // `--resume --restart` starts again (and plain `--resume` refuses).
    let mut child = spawn(&first);
    while !run.join("run.json").exists() {
        std::thread::sleep(Duration::from_millis(1));
    }
    let _ = child.kill();
    child.wait().unwrap();
    let restart = !checkpoint.exists();
    if restart {
        let refused = pursuit(&["train", "--resume", run_s]);
        assert!(!refused.status.success());
        assert!(String::from_utf8_lossy(&refused.stderr).contains("--restart"));
    }
    let mut kills = 0;
    let mut done = false;
    for attempt in 0..40 {
        let mut child = if attempt == 0 && restart {
            spawn(&["train", "--resume", run_s, "--restart"])
        } else {
            spawn(&["train", "--resume", run_s])
        };
        // Let it reach a checkpoint, then kill it at a random moment.
        let reached = Instant::now();
        while !checkpoint.exists() && reached.elapsed() < Duration::from_secs(60) {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let delay = Duration::from_millis(rng.random_range(0..300));
        if wait_or_kill(&mut child, delay) {
            done = true;
            break;
        }
        kills += 1;
        if kills >= 5 {
            // Enough kills: let it finish.
            let status = spawn(&["train", "--resume", run_s]).wait().unwrap();
            assert!(status.success());
            done = true;
            break;
        }
    }
    eprintln!("{algo}: finished after {kills} kills");
    assert!(done && kills >= 2, "the run finished after {kills} kills");
    check_run_folder(&run);
}

fn check_run_folder(run: &Path) {
    let text = std::fs::read_to_string(run.join("episodes.jsonl")).unwrap();
    assert!(text.ends_with('\n'));
    let episodes = logged_episodes(run);
    assert_eq!(
        episodes,
        (0..EPISODES).collect::<Vec<_>>(),
        "every episode exactly once"
    );
    let csv = std::fs::read_to_string(run.join("episodes.csv")).unwrap();
    let csv_episodes: Vec<u64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(csv_episodes, episodes);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/meta.json")).unwrap()).unwrap();
    assert_eq!(meta["episode"], EPISODES);
    let history = std::fs::read_dir(run.join("checkpoint.history")).unwrap().count();
    assert_eq!(history, 1, "checkpoint_keep = 2 keeps one older checkpoint");
    let run_s = run.to_str().unwrap();
    ok(&pursuit(&[
        "eval",
        "--run",
        run_s,
        "--episodes",
        "2",
        "--checkpoint",
        "last",
    ]));
    let figs = run.join("figs");
    ok(&pursuit(&[
        "plot",
        "--run",
        run_s,
        "--out",
        figs.to_str().unwrap(),
    ]));
    let report = run.join("report.html");
    ok(&pursuit(&[
        "report",
        "--run",
        run_s,
        "--out",
        report.to_str().unwrap(),
        "--episodes",
        "2",
        "--baseline",
        "planner",
        "--baseline",
        "search",
    ]));
    // The baselines named are evaluated beside the run, and only those.
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(
        html.contains(">planner<") && html.contains(">search<"),
        "the named baselines' rows"
    );
    assert!(
        !html.contains(">scripted<"),
        "no default baseline when others are named"
    );
}

#[test]
fn m3ddpg_run_killed_repeatedly_resumes_to_a_whole_folder() {
    kill_and_resume_until_done("m3ddpg", 1, &[]);
}

#[test]
fn pso_m3ddpg_run_killed_repeatedly_resumes_to_a_whole_folder() {
    kill_and_resume_until_done("pso-m3ddpg", 2, &[]);
}

#[test]
fn mappo_run_killed_repeatedly_resumes_to_a_whole_folder() {
    // Small rollouts, so that checkpoints (which fall between rollouts) come often.
    let small = ["--set", "mappo.envs=2", "--set", "mappo.rollout_steps=12"];
    kill_and_resume_until_done("mappo", 3, &small);
}
