//! `pursuit clone`: issue 8's behaviour-cloning diagnostic. Clones a scripted interceptor
//! (`--teacher`) into an actor of the preset's widths (DAgger,
//! `pursuit_learn::tools::behaviour_clone`), then evaluates the clone and its teacher on the same
//! fresh episodes, per strategy: if the clone falls short of its teacher, the observation
//! encoding or the actor's size is what limits a learner; if it matches, the reinforcement
//! learning is.

use crate::{eval, scenario_file};
use anyhow::{ensure, Result};
use pursuit_learn::tools::behaviour_clone::{clone_policy, CloneConfig};
use pursuit_learn::ActorPolicy;
use pursuit_sim::{Baseline, EvalPlan, StrategyChoice};
use serde_json::json;
use std::path::Path;

/// What `pursuit clone` was asked for.
pub struct CloneRequest<'a> {
    /// The preset.
    pub config: &'a Path,
    /// `--set` overrides of the preset.
    pub overrides: &'a [String],
    /// The scripted policy cloned.
    pub teacher: Baseline,
    /// DAgger settings.
    pub clone: CloneConfig,
    /// Evaluation episodes per strategy.
    pub eval_episodes: u64,
    /// Evaluation seed (keep it apart from `clone.seed`).
    pub eval_seed: u64,
}

/// Runs the diagnostic, printing one JSON line per DAgger round and then one per policy and
/// strategy.
pub fn run(request: CloneRequest<'_>) -> Result<()> {
    if let Some((field, value, reason)) = request.clone.invalid_field() {
        anyhow::bail!("--{} {reason}, got {value}", field.replace('_', "-"));
    }
    ensure!(
        request.eval_episodes >= 1,
        "--eval-episodes must be at least 1, got {}",
        request.eval_episodes
    );
    ensure!(
        request.eval_seed != request.clone.seed,
        "--eval-seed {} equals --seed: the clone would be evaluated on the seeds it was fitted on",
        request.eval_seed
    );
    let run = scenario_file::load_with(request.config, request.overrides)?;
    let scenario = run.scenario;
    let mut teacher = request.teacher.policy(request.clone.seed);
    let (actor, rounds) = clone_policy(
        &scenario,
        run.train.actor_hidden_widths(),
        teacher.as_mut(),
        &request.clone,
    )?;
    for r in &rounds {
        println!(
            "{}",
            json!({"kind": "round", "round": r.round, "samples": r.samples,
            "visited_mse": r.visited_mse, "fitted_mse": r.fitted_mse})
        );
    }
    let obs_dim = actor.widths()[0];
    let mut clone = ActorPolicy::new(vec![actor], scenario.n_pursuers(), obs_dim);
    let plan = EvalPlan::new(request.eval_episodes, request.eval_seed).with_gamma(run.train.gamma);
    for strategy in StrategyChoice::ALL {
        for (name, policy) in [
            ("clone", &mut clone as &mut dyn pursuit_sim::Policy),
            (request.teacher.name(), teacher.as_mut()),
        ] {
            let stats = eval::evaluate_into(&scenario, strategy, policy, plan, None)?;
            println!("{}", json!({"kind": "eval", "policy": name, "stats": stats}));
        }
    }
    Ok(())
}
