//! `pursuit reproduce`: the paper's experiment from one command. Trains MADDPG, M3DDPG and
//! PSO-M3DDPG for K seeds on a shipped preset (runs in parallel over the cores), renders a
//! trajectory of the first PSO-M3DDPG run against each evader strategy, and writes the
//! report (which evaluates every run and the scripted and random baselines).

use crate::{eval::evaluate_into, report};
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pursuit_learn::{Algorithm, Member, RunConfig, RunPolicy, Trainer};
use pursuit_sim::{EvalPlan, StrategyChoice};
use pursuit_viz::render::{read_trajectories, render_episode};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The presets `reproduce` knows, embedded so that it runs from any folder.
fn preset_text(name: &str) -> Result<&'static str> {
    Ok(match name {
        "paper-2v2" => include_str!("../../../configs/paper-2v2.toml"),
        "paper-4v2" => include_str!("../../../configs/paper-4v2.toml"),
        "paper-2v2-inward" => include_str!("../../../configs/paper-2v2-inward.toml"),
        "paper-4v2-inward" => include_str!("../../../configs/paper-4v2-inward.toml"),
        other => bail!(
            "unknown preset `{other}`: expected paper-2v2, paper-4v2, paper-2v2-inward or paper-4v2-inward"
        ),
    })
}

const ALGORITHMS: [Algorithm; 3] = [Algorithm::Maddpg, Algorithm::M3ddpg, Algorithm::PsoM3ddpg];

/// Runs the whole experiment into `out`: `runs/ALGO-sSEED/`, `trajectories/`, `report.html`.
pub fn run(preset: &str, seeds: u64, rounds: Option<u64>, episodes: u64, out: &Path) -> Result<()> {
    if seeds == 0 {
        bail!("--seeds must be at least 1, got 0");
    }
    let config = RunConfig::from_toml_str(preset_text(preset)?).context("in the embedded preset")?;
    let rounds = rounds.unwrap_or(config.train.episodes);
    if rounds == 0 {
        bail!("--rounds must be at least 1, got 0");
    }
    let jobs: Vec<(Algorithm, u64, PathBuf)> = ALGORITHMS
        .iter()
        .flat_map(|&a| (1..=seeds).map(move |s| (a, s)))
        .map(|(a, s)| (a, s, out.join("runs").join(format!("{}-s{s}", a.name()))))
        .collect();
    // An earlier `reproduce` into the same folder is continued, but only if it is the same
    // experiment: a folder made from another preset, algorithm or seed is refused.
    for (algorithm, seed, dir) in &jobs {
        check_same_run(dir, &config, *algorithm, *seed)?;
    }
    let stop = crate::interrupt::flag()?;
    let bar = ProgressBar::new(rounds * jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} episodes over {msg} [{elapsed_precise}, eta {eta}]",
        )
        .expect("valid progress template"),
    );
    bar.set_message(format!("{} runs", jobs.len()));
    jobs.par_iter()
        .map(|(algorithm, seed, dir)| -> Result<()> {
            let mut trainer = if pursuit_learn::checkpoint::load(dir).is_ok() {
                Trainer::resume(dir)?
            } else if dir.join("config.toml").exists() {
                // Stopped before its first checkpoint: nothing to continue from.
                Trainer::restart(dir)?
            } else {
                Trainer::new(config.clone(), *algorithm, *seed, dir)?
            };
            bar.inc(trainer.episodes_done().min(rounds));
            trainer.run(rounds, &stop, &mut |_| bar.inc(1))?;
            Ok(())
        })
        .collect::<Result<Vec<()>>>()?;
    bar.finish_and_clear();
    if crate::interrupt::requested() {
        bail!(
            "stopped; run the same command again to continue from the checkpoints in {}",
            out.display()
        );
    }

    let pso_run = &jobs
        .iter()
        .find(|j| j.0 == Algorithm::PsoM3ddpg)
        .expect("a PSO-M3DDPG run")
        .2;
    let mut trained = RunPolicy::load(pso_run, Member::Learner, None)?;
    let plan = EvalPlan::new(1, 0).with_gamma(trained.run.train.gamma);
    let traj_dir = out.join("trajectories");
    std::fs::create_dir_all(&traj_dir)?;
    for strategy in StrategyChoice::ALL {
        let file = traj_dir.join(format!("pso-m3ddpg-{}.jsonl", strategy.name()));
        evaluate_into(
            &trained.run.scenario,
            strategy,
            &mut trained.policy,
            plan,
            Some(&file),
        )?;
        let episodes = read_trajectories(&file)?;
        let picture_dir = traj_dir.join(strategy.name());
        for ep in &episodes {
            crate::interrupt::check("rendering")?;
            render_episode(ep, &picture_dir)?;
        }
    }
    let note = format!(
        "preset {preset}, {rounds} training rounds per run, seeds 1-{seeds}, {episodes} evaluation episodes per row; \
         made by `pursuit reproduce --preset {preset} --seeds {seeds} --rounds {rounds} --episodes {episodes}`"
    );
    let dirs: Vec<PathBuf> = jobs.into_iter().map(|j| j.2).collect();
    report::run(&dirs, &out.join("report.html"), episodes, 0, &note).map_err(|e| {
        if crate::interrupt::requested() {
            e.context(format!(
                "stopped; the runs are trained, run the same command again to evaluate and report into {}",
                out.display()
            ))
        } else {
            e
        }
    })
}

/// Refuses to continue `dir` when it holds a run of another config, algorithm or seed.
fn check_same_run(dir: &Path, config: &RunConfig, algorithm: Algorithm, seed: u64) -> Result<()> {
    let config_path = dir.join("config.toml");
    if !config_path.exists() {
        return Ok(());
    }
    let text = std::fs::read_to_string(&config_path)
        .with_context(|| format!("cannot read {}", config_path.display()))?;
    let theirs: toml::Table = text
        .parse()
        .with_context(|| format!("in {}", config_path.display()))?;
    let ours: toml::Table = config.to_toml_string().parse().expect("a resolved config parses");
    if let Some(key) = first_difference(&ours, &theirs, "") {
        bail!(
            "{} holds a run of another config (`{key}` differs from this preset's); \
             choose another --out or remove that folder",
            dir.display()
        );
    }
    if let Ok(identity) = pursuit_learn::identity::RunIdentity::read(dir) {
        if identity.algorithm != algorithm.name() || identity.seed != seed {
            bail!(
                "{} holds a {} run with seed {}, not {} with seed {seed}; choose another --out",
                dir.display(),
                identity.algorithm,
                identity.seed,
                algorithm.name()
            );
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
