//! `pursuit rollout`: play K episodes with a baseline policy and write them as trajectories.

use crate::{baseline::baseline_policy, output_file::AtomicFile, scenario_file};
use anyhow::Result;
use pursuit_sim::{derive_seed, run_episode, trajectory::TrajectoryWriter, PursuitEnv};
use std::path::Path;

/// Plays `episodes` episodes (episode k uses seed `derive_seed(seed, k)`) into `out`.
pub fn run(config: &Path, policy: &str, seed: u64, episodes: u64, out: &Path) -> Result<()> {
    let file = scenario_file::load(config)?;
    let mut policy = baseline_policy(policy, seed)?;
    let mut env = PursuitEnv::new(file.scenario)?;
    let mut output = AtomicFile::create(out)?;
    let mut writer = TrajectoryWriter::new(output.writer());
    for k in 0..episodes {
        run_episode(
            &mut env,
            policy.as_mut(),
            derive_seed(seed, k),
            k,
            Some(&mut writer),
        )?;
    }
    writer.finish()?;
    output.commit()
}
