//! Shared by the two-sided game's test binaries: the tiny duel they train on.

use pursuit_runs::run_config::RunConfig;
use pursuit_sim::SidePolicy;

/// `tests/data/smoke-1v1.toml` made two-sided with two pursuers and a short warm-up.
pub fn smoke_duel() -> RunConfig {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/smoke-1v1.toml")).unwrap();
    let mut run = RunConfig::from_toml_str(&text).unwrap();
    run.scenario.pursuers.count = 2;
    run.scenario.evaders.policy = Some(SidePolicy::Learned);
    run.train.warmup_steps = 100;
    run
}
