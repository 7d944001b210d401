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
        let elapsed = start.elapsed().as_secs_f64();
        Ok(TrainSummary {
            episodes: self.episodes_done,
            env_steps: self.env_steps,
            wall_s: self.wall_before + elapsed,
            env_steps_per_s: (self.env_steps - steps_before) as f64 / elapsed.max(1e-9),
            interrupted: self.episodes_done < target,
        })
    }
}
