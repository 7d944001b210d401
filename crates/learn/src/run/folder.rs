//! The run folder's life cycle: created for a fresh run (`config.toml`, `run.json`, empty
//! logs; an existing run is refused before anything is written), cleared for a restart of a
//! folder a kill left without a checkpoint, and brought back to a checkpoint for a resume
//! (random state, logs cut back, the best evaluation so far).

use super::checkpoint::{self, CheckpointMeta};
use super::evaluation::better_eval;
use crate::error::{LearnError, Result};
use pursuit_runs::atomic_file::write_atomically;
use pursuit_runs::config::Algorithm;
use pursuit_runs::folder_kind::{claim, folder_kind, FolderKind};
use pursuit_runs::identity::{RunIdentity, RUN_IDENTITY};
use pursuit_runs::logging::{EpisodeLog, EvalLog};
use pursuit_runs::run_config::RunConfig;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Creates the run folder `dir` for a fresh run: `config.toml`, `run.json` and empty logs. A
/// folder that already holds a run is refused before anything is written.
pub(crate) fn create(
    run: &RunConfig,
    algorithm: Algorithm,
    seed: u64,
    dir: &Path,
) -> Result<(EpisodeLog, EvalLog)> {
    if dir.join("checkpoint").exists() || dir.join("episodes.jsonl").exists() {
        return Err(LearnError::checkpoint(
            dir,
            "it already holds a run; use --resume to continue it or choose another --out",
        ));
    }
    match folder_kind(dir)? {
        FolderKind::League | FolderKind::Other => claim(dir, FolderKind::Run)?,
        FolderKind::Unstarted | FolderKind::Run | FolderKind::Exploit => {}
    }
    std::fs::create_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
    // Each file whole or not at all, `run.json` last: a folder killed before it is complete
    // holds no run yet, and the command that made it starts it again.
    write_atomically(&dir.join("config.toml"), run.to_toml_string().as_bytes())?;
    RunIdentity {
        algorithm: algorithm.name().to_string(),
        seed,
    }
    .write(dir)?;
    let log = EpisodeLog::create_for(dir, run.scenario.learned_evaders())?;
    let eval_log = EvalLog::create(dir)?;
    Ok((log, eval_log))
}

/// The run's config, algorithm and seed from a folder a kill left without a checkpoint, its
/// logs and partial checkpoints removed (for a restart from episode 0). A folder that has a
/// checkpoint is refused.
pub(crate) fn prepare_restart(dir: &Path) -> Result<(RunConfig, Algorithm, u64)> {
    if checkpoint::load(dir).is_ok() {
        return Err(LearnError::checkpoint(
            dir,
            "it has a checkpoint; resume it with --resume alone (a restart would discard it)",
        ));
    }
    let config_path = dir.join("config.toml");
    let text = std::fs::read_to_string(&config_path).map_err(|e| LearnError::io(&config_path, e))?;
    let run = RunConfig::from_toml_str(&text)?;
    let identity = RunIdentity::read(dir)?;
    let algorithm = Algorithm::parse(&identity.algorithm).ok_or_else(|| {
        LearnError::checkpoint(
            dir,
            format!("unknown algorithm `{}` in {RUN_IDENTITY}", identity.algorithm),
        )
    })?;
    clear_outputs(dir)?;
    Ok((run, algorithm, identity.seed))
}

/// Removes a run folder's logs and checkpoints.
pub(crate) fn clear_outputs(dir: &Path) -> Result<()> {
    for name in [
        "episodes.jsonl",
        "episodes.csv",
        "evals.jsonl",
        "generations.jsonl",
        "updates.jsonl",
    ] {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_file(&path).map_err(|e| LearnError::io(&path, e))?;
        }
    }
    for leftover in ["checkpoint", "checkpoint.partial", "checkpoint.old"] {
        let path = dir.join(leftover);
        if path.exists() {
            std::fs::remove_dir_all(&path).map_err(|e| LearnError::io(&path, e))?;
        }
    }
    Ok(())
}

/// What every resume restores besides the learner: the random state, the logs cut back to the
/// checkpoint, and the best periodic evaluation so far.
pub(crate) fn resumed_state(
    dir: &Path,
    meta: &CheckpointMeta,
    path: &Path,
) -> Result<(ChaCha8Rng, EpisodeLog, EvalLog, Option<[f64; 2]>)> {
    let rng = meta
        .rng
        .restore()
        .ok_or_else(|| LearnError::checkpoint(path, "unreadable random state"))?;
    let log = EpisodeLog::resume(dir, meta.episode)?;
    let eval_log = EvalLog::resume(dir, meta.episode)?;
    // `checkpoint/best` may come from an evaluation after the last checkpoint: a resumed run
    // replaces it only with a better one.
    let best_eval = match checkpoint::has_best(dir) {
        true => {
            let (_, best, _) = checkpoint::load_which(dir, checkpoint::Which::Best)?;
            better_eval(meta.best_eval, best.best_eval)
        }
        false => meta.best_eval,
    };
    Ok((rng, log, eval_log, best_eval))
}

/// The algorithm the run in `dir` trains: `run.json`, or for runs made before it existed the
/// checkpoint.
pub fn recorded_identity(dir: &Path) -> Result<RunIdentity> {
    match RunIdentity::read(dir) {
        Ok(identity) => Ok(identity),
        Err(_) => {
            let (meta, _) = checkpoint::read_meta(dir, checkpoint::Which::Last)?;
            Ok(RunIdentity {
                algorithm: meta.algorithm,
                seed: meta.seed,
            })
        }
    }
}
