//! The unseen scenarios of `configs/unseen/` are their base presets with a few values changed,
//! exactly the `--set` overrides their results were first measured with (docs/results.md,
//! "Unseen scenarios"). If a preset changes, its unseen files must follow, and this says so.

use pursuit_runs::RunConfig;
use std::path::Path;

fn load(path: &str, overrides: &[&str]) -> RunConfig {
    let full = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(path);
    let text = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()));
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    RunConfig::from_toml_str_with(&text, &overrides).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn check(unseen: &str, base: &str, overrides: &[&str]) {
    let file = load(&format!("configs/unseen/{unseen}.toml"), &[]);
    let expected = load(&format!("configs/{base}.toml"), overrides);
    assert_eq!(
        file, expected,
        "configs/unseen/{unseen}.toml is not {base} with {overrides:?}"
    );
    // And it differs from its base: the scenario is in fact unseen.
    assert_ne!(file, load(&format!("configs/{base}.toml"), &[]));
}

#[test]
fn g1_is_the_inward_preset_at_6v3_on_700_m() {
    check(
        "g1-6v3",
        "paper-4v2-inward",
        &[
            "pursuers.count=6",
            "evaders.count=3",
            "field.width=700",
            "field.height=700",
            "episode.dt=0.5",
            "episode.max_steps=600",
            "sensing.capture_radius=25",
        ],
    );
}

#[test]
fn g2_is_the_inward_preset_at_3v1_on_400_m() {
    check(
        "g2-3v1",
        "paper-4v2-inward",
        &[
            "pursuers.count=3",
            "evaders.count=1",
            "field.width=400",
            "field.height=400",
            "episode.dt=2.0",
            "episode.max_steps=150",
            "sensing.capture_radius=40",
        ],
    );
}

#[test]
fn g3_is_paper_4v2_at_6v2_on_600_m() {
    check(
        "g3-6v2",
        "paper-4v2",
        &[
            "pursuers.count=6",
            "field.width=600",
            "field.height=600",
            "episode.dt=1.5",
            "episode.max_steps=200",
            "sensing.capture_radius=35",
        ],
    );
}

#[test]
fn g4_is_paper_4v2_at_8v4_on_700_m() {
    check(
        "g4-8v4",
        "paper-4v2",
        &[
            "pursuers.count=8",
            "evaders.count=4",
            "field.width=700",
            "field.height=700",
        ],
    );
}
