//! Behaviour cloning of a scripted pursuer policy into the learner's actor network: issue 8's
//! diagnostic of whether the observation encoding and the actor's size can express a policy
//! as good as the scripted interceptor, apart from whether reinforcement learning finds it.
//!
//! DAgger (Ross, Gordon and Bagnell, AISTATS 2011; docs/model.md §7b, eq. M10): the first round flies the teacher; every
//! later round flies the clone and labels each state it visits with the teacher's action, so
//! the data covers the states the clone itself reaches. After each round the actor is fitted
//! again on everything collected so far, by mean squared error between its tanh outputs and
//! the teacher's normalised actions. The actor has the widths the trainer would give it
//! (`[train] hidden`), one network shared by the pursuers.

use crate::error::{LearnError, Result};
use crate::nets::adam::Adam;
use crate::nets::network::{matrix, Mlp, OutputActivation};
use crate::run::policy::ActorPolicy;
use candle_core::Device;
use pursuit_sim::{derive_seed, Policy, PursuitEnv, ScenarioConfig};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

/// The actor `train.actor_init` asks a fresh run to start from: a DAgger clone of a scripted
/// teacher (on its own seed stream, apart from the VecEnv's), or none for random weights.
pub(crate) fn initial_actor(run: &pursuit_runs::run_config::RunConfig, seed: u64) -> Result<Option<Mlp>> {
    use pursuit_runs::config::ActorInit;
    let teacher: Option<Box<dyn Policy>> = match run.train.actor_init {
        ActorInit::Random => None,
        ActorInit::CloneInterceptor => Some(Box::new(pursuit_sim::ScriptedInterceptor)),
        ActorInit::CloneExitAware => Some(Box::new(pursuit_sim::ExitAwareInterceptor)),
        ActorInit::ClonePlanner => Some(Box::new(pursuit_sim::Planner)),
        ActorInit::CloneBeliefPlanner => Some(pursuit_sim::Baseline::BeliefPlanner.policy(seed)),
        ActorInit::CloneSearch => Some(pursuit_sim::Baseline::Search.policy(derive_seed(seed, u64::MAX - 1))),
    };
    let Some(mut teacher) = teacher else {
        return Ok(None);
    };
    let cfg = CloneConfig {
        rounds: run.train.clone_rounds,
        episodes_per_round: run.train.clone_episodes_per_round,
        ..CloneConfig::standard(derive_seed(seed, u64::MAX))
    };
    let (actor, _) = clone_policy(
        &run.scenario,
        run.train.actor_hidden_widths(),
        teacher.as_mut(),
        &cfg,
    )?;
    Ok(Some(actor))
}

/// How much data and fitting the clone gets.
#[derive(Debug, Clone)]
pub struct CloneConfig {
    /// DAgger rounds (the first flies the teacher).
    pub rounds: usize,
    /// Episodes flown per round.
    pub episodes_per_round: u64,
    /// Passes over all the data collected so far after each round.
    pub epochs: usize,
    /// Rows per gradient step.
    pub batch_size: usize,
    /// Adam's learning rate.
    pub lr: f64,
    /// Seed of the networks, the shuffling and the episodes (episode k of round r uses
    /// `derive_seed(derive_seed(seed, r), k)`).
    pub seed: u64,
}

impl CloneConfig {
    /// The budget `pursuit clone` uses by default and `train.actor_init` starts from (its rounds
    /// and episodes are `train.clone_rounds` and `train.clone_episodes_per_round`): 6 rounds of
    /// 200 episodes, 8 epochs, batch 256, lr 1e-3.
    pub fn standard(seed: u64) -> Self {
        CloneConfig {
            rounds: 6,
            episodes_per_round: 200,
            epochs: 8,
            batch_size: 256,
            lr: 1e-3,
            seed,
        }
    }

    /// The first setting out of range, as (field, value, what it must be); `None` when all
    /// are usable. `pursuit clone` names the field as its flag, the library as `clone.FIELD`.
    pub fn invalid_field(&self) -> Option<(&'static str, String, &'static str)> {
        let counts = [
            ("rounds", self.rounds as u64),
            ("episodes_per_round", self.episodes_per_round),
            ("epochs", self.epochs as u64),
            ("batch_size", self.batch_size as u64),
        ];
        if let Some((field, value)) = counts.into_iter().find(|&(_, v)| v < 1) {
            return Some((field, value.to_string(), "must be at least 1"));
        }
        (!(self.lr.is_finite() && self.lr > 0.0))
            .then(|| ("lr", self.lr.to_string(), "must be a positive number"))
    }

    fn validate(&self) -> Result<()> {
        match self.invalid_field() {
            Some((field, value, reason)) => Err(LearnError::config(&format!("clone.{field}"), value, reason)),
            None => Ok(()),
        }
    }
}

/// What one DAgger round did.
#[derive(Debug, Clone, Serialize)]
pub struct CloneRound {
    /// Round index (0: the teacher flew).
    pub round: usize,
    /// Observation rows collected so far.
    pub samples: usize,
    /// Mean squared error on the round's new rows before fitting (the clone's error on the
    /// states it visits itself; null in round 0, before any fitting).
    pub visited_mse: Option<f64>,
    /// Mean squared error over all rows after fitting.
    pub fitted_mse: f64,
}

/// Episodes flown so far by every clone of this process, so that a caller that starts one
/// inside a learner's construction (`train` with `train.actor_init = "clone-..."`) can show its
/// progress from another thread: read it before and poll the difference. The count only grows.
static EPISODES_FLOWN: AtomicU64 = AtomicU64::new(0);

/// [`EPISODES_FLOWN`]'s value now.
pub fn clone_episodes_flown() -> u64 {
    EPISODES_FLOWN.load(Ordering::Relaxed)
}

/// Clones `teacher` into an actor with `hidden` layers for the scenario's pursuers. Returns
/// the fitted actor and one line per round.
pub fn clone_policy(
    scenario: &ScenarioConfig,
    hidden: &[usize],
    teacher: &mut dyn Policy,
    cfg: &CloneConfig,
) -> Result<(Mlp, Vec<CloneRound>)> {
    cfg.validate()?;
    let mut env = PursuitEnv::new(scenario.clone())?;
    let (n, obs_dim) = (env.n(), env.observation_dim());
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut widths = vec![obs_dim];
    widths.extend(hidden);
    widths.push(2);
    let actor = Mlp::new(&widths, OutputActivation::Tanh, &mut rng, &Device::Cpu)?;
    let mut adam = Adam::new(&actor, cfg.lr);
    let mut obs_rows: Vec<f32> = Vec::new();
    let mut labels: Vec<f32> = Vec::new();
    let mut report = Vec::with_capacity(cfg.rounds);
    let mut obs = vec![0.0f32; n * obs_dim];
    let mut teacher_actions = vec![0.0f32; 2 * n];
    let mut clone_actions = vec![0.0f32; 2 * n];
    let mut rewards = vec![0.0f32; n];
    for round in 0..cfg.rounds {
        let start = labels.len() / 2;
        let mut student = (round > 0).then(|| ActorPolicy::new(vec![actor.clone()], n, obs_dim));
        let round_seed = derive_seed(cfg.seed, round as u64);
        let mut visited_error = 0.0f64;
        for k in 0..cfg.episodes_per_round {
            env.reset_into(derive_seed(round_seed, k), &mut obs)?;
            while !env.outcome().is_done() {
                teacher.act(&env.view(), &obs, &mut teacher_actions);
                obs_rows.extend_from_slice(&obs);
                labels.extend_from_slice(&teacher_actions);
                let flown = match student.as_mut() {
                    Some(s) => {
                        s.act(&env.view(), &obs, &mut clone_actions);
                        visited_error += squared_error(&clone_actions, &teacher_actions);
                        &clone_actions
                    }
                    None => &teacher_actions,
                };
                env.step_into(flown, &mut obs, &mut rewards)?;
            }
            EPISODES_FLOWN.fetch_add(1, Ordering::Relaxed);
        }
        let new_rows = labels.len() / 2 - start;
        let fitted_mse = fit(&actor, &mut adam, &obs_rows, &labels, obs_dim, cfg, &mut rng)?;
        report.push(CloneRound {
            round,
            samples: labels.len() / 2,
            visited_mse: (round > 0 && new_rows > 0).then(|| visited_error / (2 * new_rows) as f64),
            fitted_mse,
        });
    }
    Ok((actor, report))
}

fn squared_error(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum()
}

/// `cfg.epochs` shuffled passes of minibatch Adam on the mean squared error of the tanh
/// outputs; returns the error over all rows afterwards.
fn fit(
    actor: &Mlp,
    adam: &mut Adam,
    obs: &[f32],
    labels: &[f32],
    obs_dim: usize,
    cfg: &CloneConfig,
    rng: &mut ChaCha8Rng,
) -> Result<f64> {
    let rows = labels.len() / 2;
    let mut order: Vec<usize> = (0..rows).collect();
    let mut x = Vec::with_capacity(cfg.batch_size * obs_dim);
    let mut y = Vec::with_capacity(cfg.batch_size * 2);
    for _ in 0..cfg.epochs {
        order.shuffle(rng);
        for batch in order.chunks(cfg.batch_size) {
            x.clear();
            y.clear();
            for &r in batch {
                x.extend_from_slice(&obs[r * obs_dim..(r + 1) * obs_dim]);
                y.extend_from_slice(&labels[2 * r..2 * r + 2]);
            }
            let xs = matrix(&x, batch.len(), obs_dim, &Device::Cpu)?;
            let ys = matrix(&y, batch.len(), 2, &Device::Cpu)?;
            let loss = (actor.forward(&xs, true)? - ys)?.sqr()?.mean_all()?;
            let grads = loss.backward()?;
            adam.step(actor, &grads, None)?;
        }
    }
    let mut total = 0.0f64;
    for start in (0..rows).step_by(4096) {
        let end = (start + 4096).min(rows);
        let xs = matrix(
            &obs[start * obs_dim..end * obs_dim],
            end - start,
            obs_dim,
            &Device::Cpu,
        )?;
        let out = actor.forward(&xs, false)?.flatten_all()?.to_vec1::<f32>()?;
        total += squared_error(&out, &labels[2 * start..2 * end]);
    }
    Ok(total / (2 * rows.max(1)) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_sim::ScriptedInterceptor;

    fn scenario() -> ScenarioConfig {
        let mut s = ScenarioConfig::default();
        s.validate().unwrap();
        s.episode.max_steps = 60;
        s
    }

    #[test]
    fn refuses_zero_rounds_naming_the_key() {
        let cfg = CloneConfig {
            rounds: 0,
            episodes_per_round: 1,
            epochs: 1,
            batch_size: 8,
            lr: 1e-3,
            seed: 0,
        };
        let err = clone_policy(&scenario(), &[16], &mut ScriptedInterceptor, &cfg).unwrap_err();
        assert!(err.to_string().contains("clone.rounds"), "{err}");
    }

    #[test]
    fn fitting_lowers_the_error_on_the_teachers_states() {
        // An actor that outputs about zero has an error near the labels' mean square (the
        // interceptor's throttle is always 1, so at least 0.5); a few epochs must cut it well
        // below that.
        let cfg = CloneConfig {
            rounds: 2,
            episodes_per_round: 4,
            epochs: 30,
            batch_size: 64,
            lr: 3e-3,
            seed: 3,
        };
        let (_, rounds) = clone_policy(&scenario(), &[32, 32], &mut ScriptedInterceptor, &cfg).unwrap();
        assert_eq!(rounds.len(), 2);
        assert!(rounds[0].visited_mse.is_none());
        assert!(rounds[1].visited_mse.is_some());
        assert!(rounds[1].samples > rounds[0].samples);
        assert!(rounds[1].fitted_mse < 0.15, "{rounds:?}");
    }
}
