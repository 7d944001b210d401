//! What every command shares: one evaluation default (the report seed of
//! experiments/seeds.toml and the tables' episode count), and `pursuit provenance`, the
//! record every results row carries (issues 41 and 42).

mod common;

use common::{ok, pursuit};

/// Every evaluating command defaults to one seed and one episode count, the report seed of
/// experiments/seeds.toml and the tables' 500 episodes, and says so in its help (issue 41).
#[test]
fn every_evaluating_command_states_one_seed_and_one_episode_default() {
    let seed = pursuit_sim::DEFAULT_EVAL_SEED.to_string();
    let episodes = pursuit_sim::DEFAULT_EVAL_EPISODES.to_string();
    // (command, its seed flag, its episodes flag)
    let commands: [(&[&str], &str, &str); 7] = [
        (&["eval"], "--seed", "--episodes"),
        (&["report"], "--seed", "--episodes"),
        (&["crossplay"], "--seed", "--episodes"),
        (&["bound"], "--seed", "--episodes"),
        (&["value-check"], "--seed", "--episodes"),
        (&["clone"], "--eval-seed", "--eval-episodes"),
        (&["exploit"], "--eval-seed", "--eval-episodes"),
    ];
    let default_of = |help: &str, flag: &str| -> String {
        let block: String = help
            .lines()
            .skip_while(|l| !l.trim_start().starts_with(&format!("{flag} ")))
            .take_while({
                let mut first = true;
                move |l| std::mem::take(&mut first) || !l.trim_start().starts_with("--")
            })
            .collect::<Vec<_>>()
            .join(" ");
        let at = block
            .find("[default: ")
            .unwrap_or_else(|| panic!("no default stated for {flag}: {block}"));
        block[at + 10..].split(']').next().unwrap().to_string()
    };
    for (command, seed_flag, episodes_flag) in commands {
        let help = ok(&pursuit(&[command, &["--help"]].concat()));
        assert_eq!(default_of(&help, seed_flag), seed, "{command:?} {seed_flag}");
        assert_eq!(
            default_of(&help, episodes_flag),
            episodes,
            "{command:?} {episodes_flag}"
        );
    }
    let reproduce = ok(&pursuit(&["reproduce", "--help"]));
    assert_eq!(default_of(&reproduce, "--episodes"), episodes);
    let rollout = ok(&pursuit(&["rollout", "--help"]));
    assert_eq!(default_of(&rollout, "--seed"), seed);
}

/// `pursuit provenance` names the commit the binary was built from and whether its code was
/// committed, as git says now (the test binary and `pursuit` are built from the same tree).
#[test]
fn provenance_names_the_commit_and_the_tree_s_state() {
    let line: serde_json::Value = serde_json::from_str(ok(&pursuit(&["provenance"])).trim()).unwrap();
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .current_dir(common::repo_root())
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let Some(head) = git(&["rev-parse", "HEAD"]) else {
        assert_eq!(line["commit"], "unknown");
        assert_eq!(line["clean"], false);
        return;
    };
    assert_eq!(line["commit"], head.as_str());
    // Changes to tracked files decide it; an untracked file may have appeared since the build
    // (CI builds the Python package beside the tests), so with one the check is one-sided.
    let code = ["--", "crates", "Cargo.toml", "Cargo.lock"];
    let tracked = git(&[&["status", "--porcelain", "--untracked-files=no"][..], &code].concat()).unwrap();
    let all = git(&[&["status", "--porcelain"][..], &code].concat()).unwrap();
    if !tracked.is_empty() {
        assert_eq!(line["clean"], false, "{tracked}");
    } else if all.is_empty() {
        assert_eq!(line["clean"], true);
    }
    assert_eq!(line["profile"], "debug");
    assert!(line["machine"]["cores"].as_u64().unwrap() >= 1);
}
