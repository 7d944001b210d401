//! The paper's experiment as a library call (`pursuit reproduce`): MADDPG, M3DDPG and
//! PSO-M3DDPG for seeds 1..=K on one preset, each into `OUT/runs/ALGO-sSEED`, trained in
//! parallel over the cores. An earlier experiment in the same folder is continued (from the
//! checkpoints, or from scratch for a run stopped before its first), but only if it is the
//! same experiment.

use crate::error::{LearnError, Result};
use crate::parts::evaluate::evaluate_into;
use crate::training::Training;
use crate::{Member, RunPolicy};
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{EvalPlan, StrategyChoice};
use pursuit_viz::render::{read_trajectories, render_episode};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The shipped presets `reproduce` runs, by name, with their TOML text embedded so that it
/// runs from any folder.
pub const PRESETS: [(&str, &str); 4] = [
    ("paper-2v2", include_str!("../../../../configs/paper-2v2.toml")),
    ("paper-4v2", include_str!("../../../../configs/paper-4v2.toml")),
    (
        "paper-2v2-inward",
        include_str!("../../../../configs/paper-2v2-inward.toml"),
    ),
    (
        "paper-4v2-inward",
        include_str!("../../../../configs/paper-4v2-inward.toml"),
    ),
];

/// The preset called `name`, parsed.
pub fn preset(name: &str) -> Result<RunConfig> {
    let (_, text) = PRESETS.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        LearnError::Request(format!(
            "unknown preset `{name}`: expected one of {}",
            names.join(", ")
        ))
    })?;
    Ok(RunConfig::from_toml_str(text)?)
}

/// The learners of the experiment, in the report's order.
pub const ALGORITHMS: [Algorithm; 3] = [Algorithm::Maddpg, Algorithm::M3ddpg, Algorithm::PsoM3ddpg];

/// One run of the experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The learner.
    pub algorithm: Algorithm,
    /// The run seed.
    pub seed: u64,
    /// Its run folder.
    pub dir: PathBuf,
}

/// Every run of the experiment with `seeds` seeds per learner into `out`.
pub fn jobs(seeds: u64, out: &Path) -> Vec<Job> {
    ALGORITHMS
        .iter()
        .flat_map(|&algorithm| (1..=seeds).map(move |seed| (algorithm, seed)))
        .map(|(algorithm, seed)| Job {
            algorithm,
            seed,
            dir: out.join("runs").join(format!("{}-s{seed}", algorithm.name())),
        })
        .collect()
}

/// Trains every job of `config` to `rounds` episodes (in parallel), first refusing a folder
/// that holds another experiment; calls `progress` with the episodes each run has done on
/// resuming and then once per episode; stops at the next episode once `stop` is raised.
pub fn train_all(
    jobs: &[Job],
    config: &RunConfig,
    rounds: u64,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<()> {
    for job in jobs {
        check_same_run(&job.dir, config, job.algorithm, job.seed)?;
    }
    jobs.par_iter()
        .map(|job| -> Result<()> {
            let dir = &job.dir;
            let mut trainer = if crate::run::checkpoint::load(dir).is_ok() {
                Training::resume(dir)?
            } else if dir.join("config.toml").exists() {
                // Stopped before its first checkpoint: nothing to continue from.
                Training::restart(dir)?
            } else {
                Training::new(config.clone(), job.algorithm, job.seed, dir)?
            };
            progress(trainer.episodes_done().min(rounds));
            trainer.run(rounds, stop, &mut |_| progress(1))?;
            Ok(())
        })
        .collect::<Result<Vec<()>>>()?;
    Ok(())
}

/// Refuses to continue `dir` when it holds a run of another config, algorithm or seed.
pub fn check_same_run(dir: &Path, config: &RunConfig, algorithm: Algorithm, seed: u64) -> Result<()> {
    let config_path = dir.join("config.toml");
    if !config_path.exists() {
        return Ok(());
    }
    let text = std::fs::read_to_string(&config_path).map_err(|e| LearnError::io(&config_path, e))?;
    let theirs: toml::Table = text
        .parse()
        .map_err(|e| LearnError::checkpoint(&config_path, format!("not a config: {e}")))?;
    let ours: toml::Table = config.to_toml_string().parse().expect("a resolved config parses");
    if let Some(key) = first_difference(&ours, &theirs, "") {
        return Err(LearnError::Mismatch(format!(
            "{} holds a run of another config (`{key}` differs from this preset's); \
             choose another --out or remove that folder",
            dir.display()
        )));
    }
    if let Ok(identity) = pursuit_runs::identity::RunIdentity::read(dir) {
        if identity.algorithm != algorithm.name() || identity.seed != seed {
            return Err(LearnError::Mismatch(format!(
                "{} holds a {} run with seed {}, not {} with seed {seed}; choose another --out",
                dir.display(),
                identity.algorithm,
                identity.seed,
                algorithm.name()
            )));
        }
    }
    Ok(())
}

/// The first dotted key whose value differs between two tables (or that only one has).
fn first_difference(a: &toml::Table, b: &toml::Table, prefix: &str) -> Option<String> {
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    for key in keys {
        let dotted = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match (a.get(key), b.get(key)) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                if let Some(d) = first_difference(x, y, &dotted) {
                    return Some(d);
                }
            }
            (x, y) if x != y => return Some(dotted),
            _ => {}
        }
    }
    None
}

/// One episode of the run in `run` (its best checkpoint, else its last) against each evader
/// strategy: `DIR/ALGO-STRATEGY.jsonl` trajectories and their pictures in `DIR/STRATEGY/`.
pub fn fly_trajectories(run: &Path, dir: &Path, stop: &AtomicBool) -> Result<()> {
    let mut trained = RunPolicy::load(run, Member::Learner, None)?;
    let plan = EvalPlan::new(1, 0).with_gamma(trained.run.train.gamma);
    std::fs::create_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
    let algorithm = trained.meta.algorithm.clone();
    for strategy in StrategyChoice::ALL {
        let file = dir.join(format!("{algorithm}-{}.jsonl", strategy.name()));
        evaluate_into(
            &trained.run.scenario,
            strategy,
            &mut trained.policy,
            plan,
            Some(&file),
            stop,
        )?;
        let pictures = dir.join(strategy.name());
        for episode in &read_trajectories(&file)? {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(LearnError::Request(
                    "interrupted by Ctrl-C during rendering".into(),
                ));
            }
            render_episode(episode, &pictures)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{preset, PRESETS};

    #[test]
    fn every_embedded_preset_parses_and_an_unknown_one_is_named() {
        for (name, _) in PRESETS {
            let run = preset(name).unwrap();
            assert_eq!(run.train.episodes, 3000, "{name}");
        }
        let err = preset("paper-8v4").unwrap_err().to_string();
        assert!(
            err.contains("`paper-8v4`") && err.contains("paper-4v2-inward"),
            "{err}"
        );
    }
}
