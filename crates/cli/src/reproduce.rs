//! `pursuit reproduce`: the paper's experiment from one command. Trains MADDPG, M3DDPG and
//! PSO-M3DDPG for K seeds on a shipped preset (`pursuit_learn::apps::reproduce`, in parallel over
//! the cores) with a progress bar, renders a trajectory of the first PSO-M3DDPG run against
//! each evader strategy (`reproduce::fly_trajectories`), and writes the report (which evaluates every run and the scripted
//! and random baselines).

use crate::report;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pursuit_learn::apps::reproduce;
use pursuit_runs::config::Algorithm;
use std::path::{Path, PathBuf};

/// Runs the whole experiment into `out`: `runs/ALGO-sSEED/`, `trajectories/`, `report.html`.
pub fn run(preset: &str, seeds: u64, rounds: Option<u64>, episodes: u64, out: &Path) -> Result<()> {
    if seeds == 0 {
        bail!("--seeds must be at least 1, got 0");
    }
    let config = reproduce::preset(preset).context("in the embedded preset")?;
    let rounds = rounds.unwrap_or(config.train.episodes);
    if rounds == 0 {
        bail!("--rounds must be at least 1, got 0");
    }
    let jobs = reproduce::jobs(seeds, out);
    let stop = crate::interrupt::flag()?;
    let bar = ProgressBar::new(rounds * jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} episodes over {msg} [{elapsed_precise}, eta {eta}]",
        )
        .expect("valid progress template"),
    );
    bar.set_message(format!("{} runs", jobs.len()));
    reproduce::train_all(&jobs, &config, rounds, &stop, &|k| bar.inc(k))?;
    bar.finish_and_clear();
    if crate::interrupt::requested() {
        bail!(
            "stopped; run the same command again to continue from the checkpoints in {}",
            out.display()
        );
    }

    // Rounds that all fall inside the warm-up leave every learner untrained: say so, since
    // the report's rows would read like a result.
    let updates: Vec<u64> = jobs
        .iter()
        .map(|j| {
            pursuit_learn::run::checkpoint::read_meta(&j.dir, pursuit_learn::run::checkpoint::Which::Last)
        })
        .map(|m| m.map(|(meta, _)| meta.updates))
        .collect::<std::result::Result<_, _>>()?;
    if updates.iter().all(|&u| u == 0) {
        eprintln!(
            "warning: no learner took an update: all {rounds} rounds fell inside train.warmup_steps = {} \
             (uniform random actions); the report shows untrained networks. Give more --rounds.",
            config.train.warmup_steps
        );
    }
    let pso_run = &jobs
        .iter()
        .find(|j| j.algorithm == Algorithm::PsoM3ddpg)
        .expect("a PSO-M3DDPG run")
        .dir;
    reproduce::fly_trajectories(pso_run, &out.join("trajectories"), &stop)?;
    let note = format!(
        "preset {preset}, {rounds} training rounds per run, seeds 1-{seeds}, {episodes} evaluation episodes per row on seed {}; \
         made by `pursuit reproduce --preset {preset} --seeds {seeds} --rounds {rounds} --episodes {episodes}`",
        pursuit_sim::DEFAULT_EVAL_SEED
    );
    let dirs: Vec<PathBuf> = jobs.into_iter().map(|j| j.dir).collect();
    let request = pursuit_learn::apps::report::ReportRequest {
        runs: &dirs,
        episodes,
        seed: pursuit_sim::DEFAULT_EVAL_SEED,
        subtitle: &note,
        crossplay: None,
        league: None,
        baselines: &[pursuit_sim::Baseline::Scripted, pursuit_sim::Baseline::Random],
    };
    report::run(&request, &out.join("report.html")).map_err(|e| {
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
