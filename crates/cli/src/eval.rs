//! `pursuit eval`: rates of a policy against one evader strategy (or the mix).

use crate::{baseline::baseline_policy, output_file::AtomicFile, scenario_file};
use anyhow::{Context, Result};
use pursuit_learn::checkpoint::Which;
use pursuit_learn::ActorPolicy;
use pursuit_sim::{
    derive_seed, run_episode, trajectory::TrajectoryWriter, EvalStats, Policy, PursuitEnv, ScenarioConfig,
    StrategyChoice,
};
use std::path::Path;

/// Parses `--strategy`.
pub fn parse_strategy(name: &str) -> Result<StrategyChoice> {
    StrategyChoice::parse(name)
        .with_context(|| format!("unknown strategy `{name}`: expected straight, curve, intelligent or mix"))
}

/// Evaluates `policy` on `scenario` with every evader flying `strategy`.
pub fn evaluate(
    mut scenario: ScenarioConfig,
    policy: &mut dyn Policy,
    strategy: StrategyChoice,
    episodes: u64,
    seed: u64,
    trajectories: Option<&Path>,
) -> Result<EvalStats> {
    scenario.evader_strategy.kind = strategy;
    scenario.validate()?;
    let m = scenario.n_evaders();
    let mut env = PursuitEnv::new(scenario)?;
    let mut summaries = Vec::with_capacity(episodes as usize);
    let mut output = trajectories.map(AtomicFile::create).transpose()?;
    let mut writer = output.as_mut().map(|o| TrajectoryWriter::new(o.writer()));
    for k in 0..episodes {
        crate::interrupt::check("evaluation")?;
        summaries.push(run_episode(
            &mut env,
            policy,
            derive_seed(seed, k),
            k,
            writer.as_mut(),
        )?);
    }
    if let Some(w) = writer {
        w.finish()?;
    }
    if let Some(o) = output {
        o.commit()?;
    }
    Ok(EvalStats::from_summaries(&summaries, m, strategy.name()))
}

/// The `eval --policy` path: a baseline on a config file with `--set` overrides.
#[allow(clippy::too_many_arguments)]
pub fn run_baseline(
    config: &Path,
    overrides: &[String],
    policy: &str,
    strategy: &str,
    episodes: u64,
    seed: u64,
    trajectories: Option<&Path>,
) -> Result<EvalStats> {
    let strategy = parse_strategy(strategy)?;
    let file = scenario_file::load_with(config, overrides)?;
    let mut policy = baseline_policy(policy, seed)?;
    evaluate(
        file.scenario,
        policy.as_mut(),
        strategy,
        episodes,
        seed,
        trajectories,
    )
}

/// Parses `--checkpoint`: `best`, `last`, or (absent) the best when the run has one.
pub fn parse_checkpoint(name: Option<&str>, dir: &Path) -> Result<Which> {
    match name {
        None if pursuit_learn::checkpoint::has_best(dir) => Ok(Which::Best),
        None | Some("last") => Ok(Which::Last),
        Some("best") => Ok(Which::Best),
        Some(other) => anyhow::bail!("unknown --checkpoint `{other}`: expected best or last"),
    }
}

/// The `eval --run` path: the deterministic actors of a trained run (its best or last
/// checkpoint), on the run's own scenario or on `config` (which must have the same numbers of
/// pursuers and evaders).
#[allow(clippy::too_many_arguments)]
pub fn run_trained(
    dir: &Path,
    member: Option<&str>,
    checkpoint: Option<&str>,
    config: Option<&Path>,
    strategy: &str,
    episodes: u64,
    seed: u64,
    trajectories: Option<&Path>,
) -> Result<EvalStats> {
    let strategy = parse_strategy(strategy)?;
    let prefix = match member {
        None => "learner".to_string(),
        Some("best") => "swarm.best".to_string(),
        Some(other) => anyhow::bail!("unknown --member `{other}`: expected best"),
    };
    // The swarm lives in the last checkpoint only.
    let which = if member.is_some() {
        Which::Last
    } else {
        parse_checkpoint(checkpoint, dir)?
    };
    let (mut policy, run, meta) = ActorPolicy::from_run(dir, &prefix, which)
        .with_context(|| format!("cannot load the run in {}", dir.display()))?;
    if member.is_some() && !meta.algorithm.starts_with("pso") {
        anyhow::bail!(
            "--member needs a PSO-M3DDPG run; {} is a {} run",
            dir.display(),
            meta.algorithm
        );
    }
    let scenario = match config {
        Some(path) => {
            let file = scenario_file::load(path)?;
            let (n, m) = (file.scenario.n_pursuers(), file.scenario.n_evaders());
            if n != run.scenario.n_pursuers() || m != run.scenario.n_evaders() {
                anyhow::bail!(
                    "{} has {n} pursuers and {m} evaders; the run was trained with {} and {}",
                    path.display(),
                    run.scenario.n_pursuers(),
                    run.scenario.n_evaders()
                );
            }
            file.scenario
        }
        None => run.scenario,
    };
    evaluate(scenario, &mut policy, strategy, episodes, seed, trajectories)
}
