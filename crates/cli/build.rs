//! Records what the binary was built from, for `pursuit provenance` (issue 42: every results
//! row names the code that made it): the commit, whether the code it is built from (crates/,
//! Cargo.toml, Cargo.lock) had uncommitted changes, the build profile and the features. Without
//! git (a source tarball) the commit reads `unknown` and the tree unclean.

use std::path::Path;
use std::process::Command;

/// The paths the binary is built from: a change elsewhere (docs, scripts) cannot move a number.
const CODE: [&str; 3] = ["crates", "Cargo.toml", "Cargo.lock"];

fn git(root: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git").arg("-C").arg(root).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let commit = git(&root, &["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let mut status = vec!["status", "--porcelain", "--"];
    status.extend(CODE);
    let clean = commit != "unknown" && git(&root, &status).is_some_and(|s| s.is_empty());
    println!("cargo:rustc-env=PURSUIT_BUILD_COMMIT={commit}");
    println!("cargo:rustc-env=PURSUIT_BUILD_CLEAN={clean}");
    println!(
        "cargo:rustc-env=PURSUIT_BUILD_PROFILE={}",
        std::env::var("PROFILE").unwrap_or_default()
    );
    let mut features: Vec<String> = std::env::vars()
        .filter_map(|(k, _)| {
            k.strip_prefix("CARGO_FEATURE_")
                .map(|f| f.to_lowercase().replace('_', "-"))
        })
        .collect();
    features.sort();
    println!("cargo:rustc-env=PURSUIT_BUILD_FEATURES={}", features.join(","));
    // Built again when a commit is made or the code changes, so the record stays true.
    for path in [".git/HEAD", ".git/index", ".git/refs"].iter().chain(CODE.iter()) {
        println!("cargo:rerun-if-changed={}", root.join(path).display());
    }
}
