//! The training loop of all three algorithms: MADDPG and M3DDPG step the trainer's `VecEnv`
//! (`trainer.rs`), PSO-M3DDPG runs whole generations (`pso_m3ddpg.rs`). It sits above both,
//! so neither imports the other.

use crate::error::Result;
use crate::logging::EpisodeRow;
use crate::pso_m3ddpg;
use crate::trainer::{TrainSummary, Trainer};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

impl Trainer {
    /// Trains until `target` episodes are finished or `stop` is raised, calling
    /// `on_episode` after each logged episode; writes a checkpoint at the end either way.
    pub fn run(
        &mut self,
        target: u64,
        stop: &AtomicBool,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<TrainSummary> {
        let start = Instant::now();
        let steps_before = self.env_steps;
        while self.episodes_done < target && !stop.load(Ordering::Relaxed) {
            if self.swarm.is_some() {
                pso_m3ddpg::run_generation(self, target, start, on_episode)?;
            } else {
                self.vector_step(target, start, on_episode, true, &mut Vec::new())?;
            }
        }
        self.save_checkpoint(start)?;
        Ok(TrainSummary::of_call(
            (self.episodes_done, self.env_steps, self.wall_before),
            steps_before,
            start,
            target,
        ))
    }
}
