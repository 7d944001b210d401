//! The first milliseconds of a run, a league and an exploit survive SIGKILL: each command is
//! killed at fixed short delays after its start (before, while and just after its folder and
//! first files are written), each time taken up again by the command a user would give, and
//! finally let finish; the finished folder must be whole. Unlike `kill_resume.rs`, whose kills
//! fall at random moments after the first checkpoint, these delays hit the start every time.
//!
//! The command after a kill is the one the folder's state calls for, and the others' refusals
//! say so: no `run.json` yet, the original `train` again (`--resume` says there is no run); a
//! run without a checkpoint, `train --resume --restart` (`--resume` alone names `--restart`); a
//! checkpoint, `train --resume`. A league or an exploit: the same command again.

mod common;

use common::{logged_episodes, ok, pursuit, repo_root, tiny_duel, SMOKE};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Kill delays after the start, in milliseconds: the process's start-up, the folder's
/// creation, its first files, the learner's setup.
const DELAYS_MS: [u64; 10] = [0, 1, 2, 4, 6, 10, 15, 25, 40, 80];

/// Starts `pursuit ARGS` and kills it `delay` later, unless it finished first (then its exit
/// must be a success). Returns whether it was killed.
fn run_and_kill(args: &[String], delay: Duration) -> bool {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .current_dir(repo_root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("pursuit starts");
    let start = Instant::now();
    while start.elapsed() < delay {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "pursuit {args:?} failed on its own: {status}");
            return false;
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    let _ = child.kill(); // SIGKILL
    child.wait().unwrap();
    true
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// The command that takes the run in `run` up again after a kill, as its state calls for;
/// checks that the commands it does not call for refuse with advice that names it.
fn next_train_command(first: &[String], run: &Path) -> Vec<String> {
    let run_s = run.to_str().unwrap();
    if !run.join("run.json").exists() {
        if run.exists() {
            let refused = pursuit(&["train", "--resume", run_s]);
            assert!(!refused.status.success());
            let text = String::from_utf8_lossy(&refused.stderr);
            assert!(text.contains("holds no run yet"), "{text}");
        }
        return first.to_vec();
    }
    if !has_checkpoint(run) {
        let refused = pursuit(&["train", "--resume", run_s]);
        assert!(!refused.status.success());
        let text = String::from_utf8_lossy(&refused.stderr);
        assert!(text.contains("--restart"), "{text}");
        return strings(&["train", "--resume", run_s, "--restart"]);
    }
    strings(&["train", "--resume", run_s])
}

/// Kills `train --algo algo` at every delay, then lets it finish; the run folder must hold
/// every episode once and load.
fn killed_early_then_finished(algo: &str, extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let run_s = run.to_str().unwrap();
    let mut first = strings(&[
        "train",
        "--config",
        SMOKE,
        "--algo",
        algo,
        "--seed",
        "5",
        "--out",
        run_s,
        "--set",
        "train.episodes=12",
        "--set",
        "train.checkpoint_every=2",
        "--set",
        "train.warmup_steps=100",
        "--set",
        "train.eval_every=6",
        "--set",
        "train.eval_episodes=2",
        "--set",
        "pso.population=2",
    ]);
    first.extend(strings(extra));
    let mut command = first.clone();
    let mut states = Vec::new();
    let mut finished = false;
    for delay in DELAYS_MS {
        if !run_and_kill(&command, Duration::from_millis(delay)) {
            finished = true;
            break;
        }
        states.push(state(&run));
        command = next_train_command(&first, &run);
    }
    eprintln!("{algo}: killed {} times, leaving {states:?}", states.len());
    assert!(
        states.len() >= 3,
        "{algo}: the run finished before its third kill"
    );
    // The last command may have finished within its delay; else the one the state calls for.
    if !finished {
        ok(&pursuit(&command.iter().map(String::as_str).collect::<Vec<_>>()));
    }
    let episodes = logged_episodes(&run);
    assert_eq!(
        episodes,
        (0..12).collect::<Vec<_>>(),
        "{algo}: every episode once"
    );
    let csv = std::fs::read_to_string(run.join("episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 13, "{algo}: a header and a row per episode");
    assert!(!leftovers(&run), "{algo}: a temporary file was left behind");
    ok(&pursuit(&[
        "eval",
        "--run",
        run_s,
        "--episodes",
        "2",
        "--checkpoint",
        "last",
    ]));
}

/// Whether the run has a checkpoint a resume reads (`checkpoint/`, or `checkpoint.old/` when
/// the kill fell between the two renames of a save), as the binary looks for it.
fn has_checkpoint(run: &Path) -> bool {
    pursuit_runs::checkpoint::find(run, pursuit_runs::checkpoint::Which::Last).is_some()
}

/// What a kill left of the run folder `run`.
fn state(run: &Path) -> &'static str {
    match (run.exists(), run.join("run.json").exists(), has_checkpoint(run)) {
        (false, ..) => "no folder",
        (true, false, _) => "no run.json",
        (true, true, false) => "no checkpoint",
        (true, true, true) => "a checkpoint",
    }
}

/// Whether `dir` (recursively) still holds the temporary sibling of an atomic write.
fn leftovers(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().any(|e| {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        name.ends_with(".partial") && e.path().is_file() || e.path().is_dir() && leftovers(&e.path())
    })
}

#[test]
fn maddpg_run_killed_in_its_first_milliseconds_finishes_whole() {
    killed_early_then_finished("maddpg", &[]);
}

#[test]
fn m3ddpg_run_killed_in_its_first_milliseconds_finishes_whole() {
    killed_early_then_finished("m3ddpg", &[]);
}

#[test]
fn pso_m3ddpg_run_killed_in_its_first_milliseconds_finishes_whole() {
    killed_early_then_finished("pso-m3ddpg", &[]);
}

#[test]
fn mappo_run_killed_in_its_first_milliseconds_finishes_whole() {
    killed_early_then_finished(
        "mappo",
        &["--set", "mappo.envs=2", "--set", "mappo.rollout_steps=12"],
    );
}

#[test]
fn league_and_exploit_killed_in_their_first_milliseconds_finish_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tiny_duel(tmp.path());
    let league = tmp.path().join("league");
    let league_s = league.to_str().unwrap();
    let grow = strings(&[
        "league",
        "--config",
        &config,
        "--out",
        league_s,
        "--iterations",
        "1",
        "--episodes",
        "4",
        "--init-episodes",
        "6",
        "--payoff-episodes",
        "4",
        "--set",
        "train.warmup_steps=50",
    ]);
    for delay in DELAYS_MS {
        if !run_and_kill(&grow, Duration::from_millis(delay)) {
            break;
        }
    }
    let out = ok(&pursuit(&grow.iter().map(String::as_str).collect::<Vec<_>>()));
    let state: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!(state["iterations"], 1, "{out}");
    assert_eq!(state["payoff"].as_array().unwrap().len(), 2);
    assert!(!leftovers(&league), "a temporary file was left in the league");

    let exploit = tmp.path().join("exploit");
    let attack = strings(&[
        "exploit",
        "--run",
        league_s,
        "--side",
        "pursuers",
        "--episodes",
        "4",
        "--eval-every",
        "2",
        "--eval-episodes",
        "4",
        "--out",
        exploit.to_str().unwrap(),
    ]);
    for delay in DELAYS_MS {
        if !run_and_kill(&attack, Duration::from_millis(delay)) {
            break;
        }
    }
    let line: serde_json::Value =
        serde_json::from_str(ok(&pursuit(&attack.iter().map(String::as_str).collect::<Vec<_>>())).trim())
            .unwrap();
    assert_eq!(line["rounds"], 4, "{line}");
    assert!(!leftovers(&exploit), "a temporary file was left in the exploit");
}
