//! `pursuit clone`, issue 8's diagnostic: clone a scripted teacher into an actor of the
//! preset's widths (DAgger, [`clone_policy`]), then evaluate the clone and its teacher on the
//! same fresh episodes, per strategy. If the clone falls short of its teacher, the observation
//! encoding or the actor's size is what limits a learner; if it matches, the reinforcement
//! learning is.

use crate::error::{LearnError, Result};
use crate::parts::behaviour_clone::{clone_policy, CloneConfig, CloneRound};
use crate::parts::evaluate::evaluate_into;
use crate::run::policy::ActorPolicy;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{Baseline, EvalPlan, EvalStats, Policy, StrategyChoice};
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// What the diagnostic was asked for.
pub struct CloneRequest<'a> {
    /// The preset: its scenario, and its `[train]` for the actor's widths and the discount.
    pub run: &'a RunConfig,
    /// The scripted policy cloned, one of [`Baseline::TEACHERS`].
    pub teacher: Baseline,
    /// DAgger settings.
    pub clone: CloneConfig,
    /// Evaluation episodes per strategy.
    pub eval_episodes: u64,
    /// Evaluation seed (kept apart from `clone.seed`).
    pub eval_seed: u64,
}

/// One evaluation line: `clone` or the teacher's name, and its statistics.
#[derive(Debug, Clone, Serialize)]
pub struct CloneEval {
    /// `clone` or the teacher's name.
    pub policy: &'static str,
    /// The evaluation.
    pub stats: EvalStats,
}

/// The DAgger rounds, then per strategy the clone's evaluation and the teacher's.
pub fn clone_beside_teacher(
    request: &CloneRequest<'_>,
    stop: &AtomicBool,
) -> Result<(Vec<CloneRound>, Vec<CloneEval>)> {
    if let Some((field, value, reason)) = request.clone.invalid_field() {
        return Err(LearnError::Request(format!(
            "--{} {reason}, got {value}",
            field.replace('_', "-")
        )));
    }
    if !Baseline::TEACHERS.contains(&request.teacher) {
        return Err(LearnError::Request(format!(
            "--teacher {}: only a scripted policy is worth cloning",
            request.teacher.name()
        )));
    }
    if request.eval_episodes == 0 {
        return Err(LearnError::Request(
            "--eval-episodes must be at least 1, got 0".into(),
        ));
    }
    if request.eval_seed == request.clone.seed {
        return Err(LearnError::Request(format!(
            "--eval-seed {} equals --seed: the clone would be evaluated on the seeds it was fitted on",
            request.eval_seed
        )));
    }
    let scenario = &request.run.scenario;
    let mut teacher = request.teacher.policy(request.clone.seed);
    let (actor, rounds) = clone_policy(
        scenario,
        request.run.train.actor_hidden_widths(),
        teacher.as_mut(),
        &request.clone,
    )?;
    let obs_dim = actor.widths()[0];
    let mut clone = ActorPolicy::new(vec![actor], scenario.n_pursuers(), obs_dim);
    let plan = EvalPlan::new(request.eval_episodes, request.eval_seed).with_gamma(request.run.train.gamma);
    let mut evals = Vec::with_capacity(2 * StrategyChoice::ALL.len());
    for strategy in StrategyChoice::ALL {
        for (policy, flown) in [
            ("clone", &mut clone as &mut dyn Policy),
            (request.teacher.name(), teacher.as_mut()),
        ] {
            let stats = evaluate_into(scenario, strategy, flown, plan, None, stop)?;
            evals.push(CloneEval { policy, stats });
        }
    }
    Ok((rounds, evals))
}
