//! Helpers shared by the `pursuit` binary's integration tests.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The tiny preset of the learning smoke test.
pub const SMOKE: &str = "crates/learn/tests/data/smoke-1v1.toml";

/// The repository root, where preset paths are relative to.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `pursuit ARGS` from the repository root.
pub fn pursuit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .current_dir(repo_root())
        .output()
        .expect("pursuit runs")
}

/// The standard output of a run that must have succeeded (its stderr in the failure message).
pub fn ok(output: &Output) -> String {
    assert!(
        output.status.success(),
        "pursuit failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout.clone()).unwrap()
}

/// The tiny two-sided preset: the smoke preset with two pursuers and one learned evader.
pub fn tiny_duel(dir: &Path) -> String {
    let text = std::fs::read_to_string(repo_root().join(SMOKE)).unwrap();
    let text = text.replace("[pursuers]\ncount = 1", "[pursuers]\ncount = 2");
    let text = text.replace(
        "[evaders]\ncount = 1",
        "[evaders]\npolicy = \"learned\"\ncount = 1",
    );
    let path = dir.join("duel.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The episode numbers of a run folder's `episodes.jsonl`, in file order.
pub fn logged_episodes(run: &Path) -> Vec<u64> {
    std::fs::read_to_string(run.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["episode"]
                .as_u64()
                .unwrap()
        })
        .collect()
}
