//! `pursuit train`: train pursuers on a preset with a progress bar, stop with Ctrl-C (a
//! checkpoint is written), continue with `--resume`.

use crate::scenario_file;
use anyhow::{bail, ensure, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pursuit_learn::{TrainSummary, Training};
use pursuit_runs::config::Algorithm;
use pursuit_runs::logging::EpisodeRow;
use serde::Serialize;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// Episodes averaged in the progress display.
const RECENT: usize = 100;

/// What `train` was asked to do.
pub enum TrainRequest {
    /// A new run.
    Fresh {
        /// Preset file.
        config: PathBuf,
        /// `--algo`; absent, the preset's `train.algorithm`.
        algo: Option<Algorithm>,
        /// Run seed.
        seed: u64,
        /// Run folder.
        out: PathBuf,
        /// `--set KEY=VALUE` overrides of the preset.
        overrides: Vec<String>,
    },
    /// Continue the run in this folder.
    Resume {
        /// Run folder.
        dir: PathBuf,
        /// Start a folder without a checkpoint again from episode 0.
        restart: bool,
        /// `--algo`, which must match the run's own.
        algo: Option<Algorithm>,
        /// `--seed`, which must match the run's own.
        seed: Option<u64>,
    },
}

/// The line printed at the end.
#[derive(Serialize)]
struct Finished<'a> {
    run: &'a Path,
    episodes: u64,
    env_steps: u64,
    wall_s: f64,
    env_steps_per_s: f64,
    before_s: f64,
    interrupted: bool,
}

/// Runs the request until the target episode count (or Ctrl-C), the learner on `device`.
pub fn run(request: TrainRequest, episodes: Option<u64>, device: &str) -> Result<()> {
    // Before anything is written: a device that cannot be opened loses nothing.
    let device = pursuit_learn::nets::device::parse_device(device)?;
    let (mut trainer, dir) = match request {
        TrainRequest::Fresh {
            config,
            algo,
            seed,
            out,
            overrides,
        } => {
            let mut run = scenario_file::load_with(&config, &overrides)?;
            // The total asked for is the run's own: its config.toml records it, so that a
            // resume continues to it.
            if let Some(episodes) = episodes {
                ensure!(episodes >= 1, "--episodes must be at least 1, got 0");
                run.train.episodes = episodes;
            }
            let Some(algo) = algo.or(run.train.algorithm) else {
                bail!(
                    "{} names no train.algorithm: give --algo maddpg|m3ddpg|pso-m3ddpg|mappo",
                    config.display()
                );
            };
            let cloning = (run.train.actor_init != pursuit_runs::config::ActorInit::Random).then(|| {
                eprintln!(
                    "cloning the teacher into the actor first (train.actor_init = {}, {} DAgger rounds); \
                     training starts after it",
                    run.train.actor_init.name(),
                    run.train.clone_rounds
                );
                CloneProgress::show(run.train.clone_rounds as u64 * run.train.clone_episodes_per_round)
            });
            let trainer = Training::new(run, algo, seed, &out);
            drop(cloning);
            (trainer?, out)
        }
        TrainRequest::Resume {
            dir,
            restart,
            algo,
            seed,
        } => {
            let trainer = Training::continue_run(&dir, restart, algo, seed)
                .with_context(|| format!("cannot resume the run in {}", dir.display()))?;
            (trainer, dir)
        }
    };
    if !device.is_cpu() {
        trainer.learner_to_device(&device)?;
    }
    let target = episodes.unwrap_or(trainer.config().train.episodes);
    if target == 0 {
        bail!("--episodes must be at least 1, got 0");
    }
    let stop = crate::interrupt::flag()?;
    let bar = ProgressBar::new(target);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} episodes [{elapsed_precise}] {msg}")
            .expect("valid progress template"),
    );
    bar.set_position(trainer.episodes_done());
    let mut recent: VecDeque<(f64, u32, u64)> = VecDeque::with_capacity(RECENT);
    let evaders = trainer.config().scenario.n_evaders() as f64;
    let started = std::time::Instant::now();
    let first_steps = std::cell::Cell::new(None::<u64>);
    let summary: TrainSummary = trainer.run(target, &stop, &mut |row: &EpisodeRow| {
        if recent.len() == RECENT {
            recent.pop_front();
        }
        recent.push_back((row.mean_reward, row.captures, row.env_steps));
        let k = recent.len() as f64;
        let reward = recent.iter().map(|r| r.0).sum::<f64>() / k;
        let capture = recent.iter().map(|r| r.1 as f64).sum::<f64>() / (k * evaders);
        let steps0 = *first_steps.get().get_or_insert(row.env_steps);
        let rate = (row.env_steps - steps0) as f64 / started.elapsed().as_secs_f64().max(1e-9);
        first_steps.set(Some(steps0));
        bar.set_position(row.episode + 1);
        bar.set_message(format!(
            "{rate:.0} env-steps/s | reward {reward:.1} | capture {:.0}% (last {})",
            100.0 * capture,
            recent.len()
        ));
    })?;
    bar.finish_and_clear();
    let finished = Finished {
        run: &dir,
        episodes: summary.episodes,
        env_steps: summary.env_steps,
        wall_s: summary.wall_s,
        env_steps_per_s: summary.env_steps_per_s,
        before_s: summary.before_s,
        interrupted: summary.interrupted,
    };
    // The rate is of this call's stepping; the time before it (a clone, earlier calls) is
    // named apart, so the two numbers do not seem to disagree.
    let before = if summary.before_s >= 0.05 {
        format!(
            ", {:.1} s of them before this call's steps (setup or clone, earlier calls)",
            summary.before_s
        )
    } else {
        String::new()
    };
    eprintln!(
        "{} {} episodes, {} env steps in {:.1} s{before} ({:.0} env-steps/s while stepping); run folder {}",
        if summary.interrupted {
            "stopped after"
        } else {
            "trained"
        },
        summary.episodes,
        summary.env_steps,
        summary.wall_s,
        summary.env_steps_per_s,
        dir.display()
    );
    println!("{}", pursuit_runs::printed::json_line(&finished));
    Ok(())
}

/// A progress bar over a clone's episodes while the learner's construction runs it
/// (`pursuit_learn::parts::behaviour_clone::clone_episodes_flown`, polled from a thread);
/// dropping it clears the bar and stops the thread.
struct CloneProgress {
    done: std::sync::Arc<std::sync::atomic::AtomicBool>,
    poller: Option<std::thread::JoinHandle<()>>,
}

impl CloneProgress {
    fn show(episodes: u64) -> Self {
        use pursuit_learn::parts::behaviour_clone::clone_episodes_flown;
        use std::sync::atomic::Ordering;
        let bar = ProgressBar::new(episodes);
        bar.set_style(
            ProgressStyle::with_template("cloning {bar:30} {pos}/{len} DAgger episodes [{elapsed_precise}]")
                .expect("valid progress template"),
        );
        let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let before = clone_episodes_flown();
        let poller = std::thread::spawn({
            let done = done.clone();
            move || {
                while !done.load(Ordering::Relaxed) {
                    bar.set_position(clone_episodes_flown() - before);
                    std::thread::sleep(std::time::Duration::from_millis(200));
                }
                bar.finish_and_clear();
            }
        });
        CloneProgress {
            done,
            poller: Some(poller),
        }
    }
}

impl Drop for CloneProgress {
    fn drop(&mut self) {
        self.done.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(poller) = self.poller.take() {
            let _ = poller.join();
        }
    }
}
