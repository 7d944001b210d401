//! One training run of any learner, as `pursuit train`, `reproduce` and `exploit` drive it: a
//! [`Training`] pairs the run folder's shared state (`run/core.rs`) with a learner
//! (`learners/`, through the trait of `run/learner.rs`) and runs the loop: advance the
//! learner, take what is due (a checkpoint, a periodic evaluation and `checkpoint/best`),
//! stop at a unit's end on the target or the stop flag, and write a checkpoint at the end
//! either way. [`kind`] is the one place learners are named.

use crate::error::{LearnError, Result};
use crate::learners::{Exploit, Frozen, MappoLearner, OffPolicy, PsoM3ddpg, Side, TwoSided};
use crate::run::checkpoint::{self, CheckpointMeta, TensorMap};
use crate::run::core::RunCore;
use crate::run::evaluation::{better_eval, crossed};
use crate::run::folder;
use crate::run::learner::{Learner, Pause};
use pursuit_runs::config::Algorithm;
use pursuit_runs::folder_kind::{claim, folder_kind, FolderKind};
use pursuit_runs::logging::{EpisodeRow, EvalRow};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::derive_seed;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How a `run` call ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainSummary {
    /// Episodes finished in total.
    pub episodes: u64,
    /// Env steps collected in total.
    pub env_steps: u64,
    /// Wall seconds in total (over resumes).
    pub wall_s: f64,
    /// Env steps per second of this call, over its stepping alone.
    pub env_steps_per_s: f64,
    /// Wall seconds counted before this call's stepping: a fresh run's setup (a clone of its
    /// teacher, `train.actor_init`) or a resumed run's earlier calls. `wall_s` includes them.
    pub before_s: f64,
    /// Stopped by the stop flag before the target.
    pub interrupted: bool,
}

/// Builds the learner a checkpoint holds.
type ResumeFn = fn(&RunCore, &TensorMap, &CheckpointMeta, &Path) -> Result<Box<dyn Learner>>;

/// How to check, build and resume one learner type.
struct LearnerKind {
    /// Refuses a config the learner cannot train, before anything is written.
    check: fn(&RunConfig) -> Result<()>,
    /// A fresh learner.
    fresh: fn(&RunCore, &mut ChaCha8Rng) -> Result<Box<dyn Learner>>,
    /// The learner a checkpoint holds.
    resume: ResumeFn,
}

impl LearnerKind {
    fn of<L: Learner>() -> Self {
        LearnerKind {
            check: L::check,
            fresh: |core, init| Ok(Box::new(L::fresh(core, init)?)),
            resume: |core, tensors, meta, path| Ok(Box::new(L::resume(core, tensors, meta, path)?)),
        }
    }
}

/// The learner that trains `algorithm` on `run` (`exploit`: an exploit run's opponent): the
/// one place learners are named. Adding a learner: its file in `learners/` and its line here.
fn kind(algorithm: Algorithm, run: &RunConfig, exploit: bool) -> LearnerKind {
    let two_sided = run.scenario.learned_evaders();
    match algorithm {
        Algorithm::Maddpg | Algorithm::M3ddpg if exploit => LearnerKind::of::<Exploit>(),
        Algorithm::Maddpg | Algorithm::M3ddpg if two_sided => LearnerKind::of::<TwoSided>(),
        Algorithm::Maddpg | Algorithm::M3ddpg => LearnerKind::of::<OffPolicy>(),
        Algorithm::PsoM3ddpg => LearnerKind::of::<PsoM3ddpg>(),
        Algorithm::Mappo => LearnerKind::of::<MappoLearner>(),
    }
}

/// A learner being trained in a run folder.
pub struct Training {
    core: RunCore,
    learner: Box<dyn Learner>,
}

impl Training {
    /// Starts a fresh run of `algorithm` in `dir` (created; an existing run there is refused).
    pub fn new(run: RunConfig, algorithm: Algorithm, seed: u64, dir: &Path) -> Result<Self> {
        claim(dir, FolderKind::Run)?;
        let kind = kind(algorithm, &run, false);
        Self::create(run, algorithm, seed, dir, kind.check, kind.fresh)
    }

    /// A fresh run whose learner `build` makes, once `check` has accepted the config and the
    /// folder exists. The learner's setup (a clone of a teacher included) counts as training
    /// time: the run's `wall_s` starts with it.
    fn create(
        run: RunConfig,
        algorithm: Algorithm,
        seed: u64,
        dir: &Path,
        check: fn(&RunConfig) -> Result<()>,
        build: impl FnOnce(&RunCore, &mut ChaCha8Rng) -> Result<Box<dyn Learner>>,
    ) -> Result<Self> {
        check(&run)?;
        let mut core = RunCore::fresh(run, algorithm, seed, dir)?;
        let setup = Instant::now();
        let learner = build(&core, &mut ChaCha8Rng::seed_from_u64(derive_seed(seed, 0)))?;
        core.wall_before = setup.elapsed().as_secs_f64();
        Ok(Training { core, learner })
    }

    /// `pursuit exploit`: a fresh run in `dir` on the two-sided run `source`'s config, in
    /// which `side` flies `source`'s trained actor, fixed and without noise, while a fresh
    /// opponent learns against it (`learners/best_response.rs`) for `episodes` rounds, evaluated every
    /// `eval_every` of them.
    pub fn exploit(
        source: &Path,
        side: Side,
        episodes: u64,
        seed: u64,
        dir: &Path,
        eval_every: u64,
    ) -> Result<Self> {
        let (mut run, trained) = crate::learners::exploit_source(source, episodes)?;
        run.train.eval_every = eval_every;
        Self::against(
            run,
            Algorithm::Maddpg,
            seed,
            dir,
            Frozen::Run(&trained),
            side,
            None,
        )
    }

    /// A fresh run of an opponent learning against `side`, frozen as `frozen` says.
    fn against(
        run: RunConfig,
        algorithm: Algorithm,
        seed: u64,
        dir: &Path,
        frozen: Frozen<'_>,
        side: Side,
        warm: Option<&crate::algorithms::m3ddpg::M3ddpg>,
    ) -> Result<Self> {
        Self::create(
            run,
            algorithm,
            seed,
            dir,
            <Exploit as Learner>::check,
            |core, init| Ok(Box::new(Exploit::against(core, init, frozen, side, warm)?)),
        )
    }

    /// A best response: a fresh run of `algorithm` (MADDPG or M3DDPG) on the two-sided `run`
    /// in `dir`, in which `side` is flown by the mixture of `members`' teams of that side
    /// with probabilities `weights` while the other side learns, from the networks of that
    /// side in `warm`'s last checkpoint when given (`learners/best_response.rs`).
    pub fn best_response(
        run: RunConfig,
        algorithm: Algorithm,
        seed: u64,
        dir: &Path,
        frozen: (Side, &[PathBuf], &[f64]),
        warm: Option<&Path>,
    ) -> Result<Self> {
        let (side, members, weights) = frozen;
        if !matches!(algorithm, Algorithm::Maddpg | Algorithm::M3ddpg) {
            return Err(LearnError::config(
                "--algo",
                algorithm.name(),
                "a best response of the two-sided game trains with maddpg or m3ddpg",
            ));
        }
        let warm = match warm {
            Some(w) => {
                let (tensors, meta, path) = checkpoint::load(w)?;
                Some(crate::learners::learner_from_checkpoint(&tensors, &meta, &path)?.2)
            }
            None => None,
        };
        let frozen = Frozen::Mixture(members, weights);
        Self::against(run, algorithm, seed, dir, frozen, side, warm.as_ref())
    }

    /// Starts the run in `dir`, which has no checkpoint, again from episode 0 with the config,
    /// algorithm and seed it was created with; its logs are discarded. A folder that has a
    /// checkpoint is refused (resume it instead).
    pub fn restart(dir: &Path) -> Result<Self> {
        let (run, algorithm, seed) = folder::prepare_restart(dir)?;
        Self::new(run, algorithm, seed, dir)
    }

    /// Continues the run in `dir` from its last checkpoint: networks, optimisers, random state
    /// and the learner's own state. Data the checkpoint does not keep (a replay buffer) starts
    /// empty, and the episodes after the checkpoint are flown anew.
    pub fn resume(dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        let algorithm = Algorithm::parse(&meta.algorithm).ok_or_else(|| {
            LearnError::checkpoint(&path, format!("unknown algorithm `{}`", meta.algorithm))
        })?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        let kind = kind(algorithm, &run, crate::learners::is_exploit(&meta));
        (kind.check)(&run)?;
        let core = RunCore::resumed(run, algorithm, dir, &meta, &path)?;
        let learner = (kind.resume)(&core, &tensors, &meta, &path)?;
        Ok(Training { core, learner })
    }

    /// `pursuit train --resume DIR`: resumes the run in `dir`, or with `restart` starts a
    /// folder without a checkpoint again. `algorithm` and `seed`, when given, must be the
    /// run's own; a folder that stopped before its first checkpoint is refused with the
    /// command that restarts it.
    pub fn continue_run(
        dir: &Path,
        restart: bool,
        algorithm: Option<Algorithm>,
        seed: Option<u64>,
    ) -> Result<Self> {
        if let Ok(identity) = folder::recorded_identity(dir) {
            if let Some(algo) = algorithm
                .map(Algorithm::name)
                .filter(|a| *a != identity.algorithm)
            {
                return Err(LearnError::Request(format!(
                    "--algo {algo} conflicts with the run in {}, which trains {}; drop --algo to resume it",
                    dir.display(),
                    identity.algorithm
                )));
            }
            if let Some(seed) = seed.filter(|s| *s != identity.seed) {
                return Err(LearnError::Request(format!(
                    "--seed {seed} conflicts with the run in {}, which has seed {}; drop --seed to resume it",
                    dir.display(),
                    identity.seed
                )));
            }
        }
        match folder_kind(dir)? {
            FolderKind::Unstarted | FolderKind::Other => {
                return Err(LearnError::Request(format!(
                    "{} holds no run yet (no run.json, logs or checkpoint: none was made there, or \
                     it was stopped before its run.json was written): start it with \
                     `pursuit train --config C --out {}`",
                    dir.display(),
                    dir.display()
                )))
            }
            FolderKind::League | FolderKind::Exploit => claim(dir, FolderKind::Run)?,
            FolderKind::Run => {}
        }
        let has_checkpoint = checkpoint::load(dir).is_ok();
        match (restart, has_checkpoint) {
            (true, _) => Self::restart(dir),
            (false, false) if dir.join("config.toml").exists() => Err(LearnError::Request(format!(
                "the run in {} has no checkpoint yet (it stopped before its first); \
                 `pursuit train --resume {} --restart` starts it again from episode 0",
                dir.display(),
                dir.display()
            ))),
            (false, _) => Self::resume(dir),
        }
    }

    /// Moves the learner's networks to `device` (`device::parse_device`); call it before
    /// `run`. Checkpoints are written from any device and always load on the CPU first.
    pub fn learner_to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        self.learner.to_device(device)
    }

    /// The resolved config.
    pub fn config(&self) -> &RunConfig {
        &self.core.run
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.core.episodes_done
    }

    /// The learner as its own type (`learners::OffPolicy`, `PsoM3ddpg`, `MappoLearner`, ...),
    /// or None when it is another.
    pub fn learner<L: 'static>(&self) -> Option<&L> {
        self.learner.as_any().downcast_ref::<L>()
    }

    /// The MADDPG / M3DDPG learner of an off-policy run (MADDPG, M3DDPG, PSO-M3DDPG, the
    /// two-sided learner, an exploit run), or None (MAPPO).
    pub fn m3ddpg(&self) -> Option<&crate::algorithms::m3ddpg::M3ddpg> {
        let any = self.learner.as_any();
        if let Some(l) = any.downcast_ref::<OffPolicy>() {
            return Some(l.learner());
        }
        if let Some(l) = any.downcast_ref::<PsoM3ddpg>() {
            return Some(l.off_policy().learner());
        }
        if let Some(l) = any.downcast_ref::<TwoSided>() {
            return Some(l.off_policy().learner());
        }
        any.downcast_ref::<Exploit>().map(|l| l.off_policy().learner())
    }

    /// Trains until `target` episodes are finished or `stop` is raised (checked at the end
    /// of each unit of work: a vector step, a rollout, a generation), calling `on_episode`
    /// after each logged episode; writes a checkpoint at the end either way.
    pub fn run(
        &mut self,
        target: u64,
        stop: &AtomicBool,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<TrainSummary> {
        let (core, learner) = (&mut self.core, &mut self.learner);
        core.call_start = Instant::now();
        core.target = target;
        let steps_before = core.env_steps;
        while core.episodes_done < target && !stop.load(Ordering::Relaxed) {
            loop {
                let pause = learner.advance(core, on_episode)?;
                take_due(core, pause, &**learner)?;
                if pause.boundary {
                    break;
                }
            }
        }
        save_checkpoint(core, &**learner)?;
        let elapsed = core.call_start.elapsed().as_secs_f64();
        Ok(TrainSummary {
            episodes: core.episodes_done,
            env_steps: core.env_steps,
            wall_s: core.wall_before + elapsed,
            before_s: core.wall_before,
            env_steps_per_s: (core.env_steps - steps_before) as f64 / elapsed.max(1e-9),
            interrupted: core.episodes_done < target,
        })
    }
}

/// What a learner's pause allows: a due checkpoint (never at the target, where the run's
/// last checkpoint follows), then a due periodic evaluation.
fn take_due(core: &mut RunCore, pause: Pause, learner: &dyn Learner) -> Result<()> {
    let train = &core.run.train;
    let done = core.episodes_done;
    if pause.checkpoint && done < core.target && crossed(train.checkpoint_every, done, core.checkpointed_at) {
        save_checkpoint(core, learner)?;
    }
    let train = &core.run.train;
    let done = core.episodes_done;
    if pause.evaluate && done <= core.target && crossed(train.eval_every, done, core.evaluated_at) {
        evaluate(core, learner)?;
    }
    Ok(())
}

/// The periodic evaluation; a better score than any before becomes `checkpoint/best`.
fn evaluate(core: &mut RunCore, learner: &dyn Learner) -> Result<()> {
    core.evaluated_at = core.episodes_done;
    let eval = learner.evaluate(core)?;
    let score = [eval.capture_rate, eval.mean_return];
    let best = eval.may_be_best && better_eval(core.best_eval, Some(score)) != core.best_eval;
    if best {
        core.best_eval = Some(score);
        let mut tensors = TensorMap::new();
        let meta = core.checkpoint_meta(learner.save(&mut tensors)?);
        checkpoint::save_best(&core.dir, &tensors, &meta)?;
    }
    let row = EvalRow {
        episode: core.episodes_done,
        env_steps: core.env_steps,
        episodes: eval.episodes,
        capture_rate: eval.capture_rate,
        success_rate: eval.success_rate,
        mean_return: eval.mean_return,
        best,
        wall_s: Some(core.wall_s()),
    };
    Ok(core.eval_log.append(&row)?)
}

/// A checkpoint of the run and its learner; the logs reach the disk before it does.
fn save_checkpoint(core: &mut RunCore, learner: &dyn Learner) -> Result<()> {
    core.checkpointed_at = core.episodes_done;
    core.log.sync()?;
    core.eval_log.sync()?;
    learner.sync_logs()?;
    let mut tensors = TensorMap::new();
    let meta = core.checkpoint_meta(learner.save(&mut tensors)?);
    checkpoint::save(&core.dir, &tensors, &meta, core.run.train.checkpoint_keep)
}
