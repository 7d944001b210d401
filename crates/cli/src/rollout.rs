//! `pursuit rollout`: play K episodes with a baseline policy and write them as trajectories.

use crate::scenario_file;
use anyhow::Result;
use pursuit_runs::atomic_file::AtomicFile;
use pursuit_sim::{episode_seed, play_episode, trajectory::TrajectoryWriter, Baseline, PursuitEnv};
use std::path::Path;

/// Plays `episodes` episodes (episode k uses seed `episode_seed(seed, k)`, as in an evaluation) of `config` with
/// its `--set` overrides into `out`.
pub fn run(
    config: &Path,
    overrides: &[String],
    policy: Baseline,
    seed: u64,
    episodes: u64,
    out: &Path,
) -> Result<()> {
    let mut file = scenario_file::load_with(config, overrides)?;
    if file.scenario.learned_evaders() {
        // As `eval` does without --evaders: the one-sided game, said out loud.
        crate::one_sided_note(config);
        file.scenario.evaders.policy = None;
    }
    let mut policy = policy.policy(seed);
    let mut env = PursuitEnv::new(file.scenario)?;
    let mut output = AtomicFile::create(out)?;
    let mut writer = TrajectoryWriter::new(output.writer());
    for k in 0..episodes {
        // Rollouts report no returns; the discount is only there to be given.
        play_episode(
            &mut env,
            policy.as_mut(),
            episode_seed(seed, k),
            k,
            1.0,
            &mut writer,
        )?;
    }
    writer.finish()?;
    Ok(output.commit()?)
}
