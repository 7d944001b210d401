//! The environment API, in the spirit of PettingZoo's ParallelEnv: `reset(seed)` and
//! `step(actions)` over the n pursuers, with the evaders driven by their manoeuvres.
//!
//! One step (docs/model.md §1-6): evaders choose accelerations from the pre-step state; every active
//! UAV moves by eq. 2; evaders within the capture radius of any pursuer are captured (they
//! leave the game and freeze); then any still-active UAV outside the closed rectangle
//! [0, W] x [0, H] fails the mission. Failure outranks success in the same step. Rewards
//! follow eqs. 31-39 with every term recorded. After a capture the allocation is run again
//! among the evaders still in the game (docs/model.md §3), unless the config keeps the reset one. The game is
//! a team game: termination and truncation are shared by all pursuers.

use crate::allocation::{allocate, Allocation};
use crate::config::{EvaderStrategy, ScenarioConfig, SideConfig, StrategyChoice};
use crate::duel::EvaderRewardTerms;
use crate::dynamics::ACTION_DIM;
use crate::dynamics::{step_eq2_with_direction, wrap_angle, Limits, UavState};
use crate::error::{ConfigError, SimError};
use crate::evader::{evader_accelerations, EvaderContext, EvaderPlan};
use crate::observation::{
    heading_directions, write_all_observations, ObservationInput, ObservationScale, NEIGHBOURS,
};
use crate::reward::RewardTerms;
use crate::spatial::SpatialGrid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

mod accessors;
mod neighbourhood;
#[cfg(test)]
pub(crate) use neighbourhood::{scan_distances2, scan_neighbours};
mod rewards;
mod snapshot;
mod step;
// The two-sided game's API of the env lives with the rest of that game (duel/).
#[path = "../../duel/env_api.rs"]
mod two_sided;

/// How an episode stands after a step; written lowercase in trajectory files and logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Still going.
    Running,
    /// Every evader captured (terminated).
    Success,
    /// An active UAV left the field (terminated).
    Failure,
    /// Step limit reached (truncated, not terminated).
    Truncated,
}

impl Outcome {
    /// Ended by termination (success or failure).
    pub fn terminated(self) -> bool {
        matches!(self, Outcome::Success | Outcome::Failure)
    }

    /// Ended by the step limit.
    pub fn truncated(self) -> bool {
        self == Outcome::Truncated
    }

    /// Ended either way.
    pub fn is_done(self) -> bool {
        self != Outcome::Running
    }

    /// `success`, `failure`, `truncated` or `running`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Running => "running",
            Outcome::Success => "success",
            Outcome::Failure => "failure",
            Outcome::Truncated => "truncated",
        }
    }
}

/// A UAV: pursuers are numbered 0..n, evaders n..n+m, in `out_of_bounds` and the like.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum AgentId {
    /// Pursuer i (`p{i}`).
    Pursuer(usize),
    /// Evader j (`e{j}`).
    Evader(usize),
}

impl std::fmt::Display for AgentId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AgentId::Pursuer(i) => write!(f, "p{i}"),
            AgentId::Evader(j) => write!(f, "e{j}"),
        }
    }
}

/// What a step reports besides observations and rewards.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Every pursuer's reward terms; `reward_terms[i].total()` is its reward.
    pub reward_terms: Vec<RewardTerms>,
    /// Evaders captured at this step.
    pub captured: Vec<usize>,
    /// UAVs that left the field at this step.
    pub out_of_bounds: Vec<AgentId>,
    /// Pursuer pairs that came within `reward.danger_distance` at this step.
    pub collisions: usize,
    /// The episode's state after the step.
    pub outcome: Outcome,
}

/// The result of `PursuitEnv::step`.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Each pursuer's observation.
    pub observations: Vec<Vec<f32>>,
    /// Each pursuer's reward r_i.
    pub rewards: Vec<f32>,
    /// The episode ended by success or failure (no bootstrap).
    pub terminated: bool,
    /// The episode hit the step limit (bootstrap).
    pub truncated: bool,
    /// Reward terms, events and outcome.
    pub info: StepInfo,
}

/// One battlefield episode at a time, seeded at reset. Serialisable whole
/// ([`PursuitEnv::snapshot`]), so that a copy made anywhere steps exactly like its original.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PursuitEnv {
    config: ScenarioConfig,
    pursuer_limits: Limits,
    evader_limits: Limits,
    scale: ObservationScale,
    #[serde(with = "crate::seed::rng_state")]
    rng: ChaCha8Rng,
    seed: u64,
    t: u32,
    outcome: Outcome,
    pursuers: Vec<UavState>,
    evaders: Vec<UavState>,
    evader_active: Vec<bool>,
    /// Whether each pursuer is still in the game: always, except under
    /// `episode.exit_rule = "swarm"`, where a pursuer's exit takes it out.
    pursuer_active: Vec<bool>,
    /// Evaders that escaped this episode (swarm rules: left the field while in the game).
    escaped: usize,
    plans: Vec<EvaderPlan>,
    allocation: Allocation,
    team_formed: Vec<bool>,
    /// Pursuer pairs (a < b, ascending) within the danger distance now, and at the update
    /// before (`neighbourhood.rs`). The fields derived from the positions (marked skip) are
    /// left out of a snapshot and computed again when it is read (`snapshot.rs`).
    close_pairs: Vec<(u32, u32)>,
    #[serde(skip)]
    close_before: Vec<(u32, u32)>,
    /// Spatial queries through the grids below (teams of `INDEXED_FROM` pursuers or more)
    /// rather than scans (`neighbourhood.rs`).
    indexed: bool,
    /// The active pursuers at their current positions (indexed teams only).
    #[serde(skip)]
    pursuer_grid: SpatialGrid,
    /// The active evaders at their current positions (indexed teams only).
    #[serde(skip)]
    evader_grid: SpatialGrid,
    /// Each pursuer's nearest active others within the communication range (its observation's
    /// neighbour slots), `neighbourhood::EMPTY` for a slot left.
    #[serde(skip)]
    neighbours: Vec<[usize; NEIGHBOURS]>,
    /// Each pursuer's squared distance to its nearest active other, exact below the safe
    /// distance (all the danger term reads); infinity where none is that near.
    #[serde(skip)]
    nearest_other2: Vec<f64>,
    // Per-step records, reused so that a step allocates nothing.
    applied: Vec<(f64, f64)>,
    /// (sin, cos) of each pursuer's heading after the step: its velocity's direction.
    pursuer_direction: Vec<(f64, f64)>,
    /// Squared pursuer-pursuer distances of the current state, n x n (scanning teams only;
    /// empty for indexed ones).
    #[serde(skip)]
    pursuer_distance2: Vec<f64>,
    /// (sin, cos) of every UAV's current heading, pursuers then evaders, for observations.
    directions: Vec<(f64, f64)>,
    evader_requests: Vec<(f64, f64)>,
    /// The sub-teams of the current targets: evader j's active pursuers are
    /// `members[member_start[j]..member_start[j + 1]]` (the team bonus; reused).
    #[serde(skip)]
    member_start: Vec<u32>,
    #[serde(skip)]
    members: Vec<u32>,
    /// The pursuers an intelligent evader may detect this step (reused).
    #[serde(skip)]
    near_scratch: Vec<UavState>,
    /// Their indices on the grid path (reused).
    #[serde(skip)]
    near_index: Vec<usize>,
    distance_before: Vec<f64>,
    /// The evader r_d and r_a measure each pursuer against this step.
    shaping_target: Vec<usize>,
    terms: Vec<RewardTerms>,
    captured_now: Vec<usize>,
    out_now: Vec<AgentId>,
    collisions_now: usize,
    /// The allocation was run again at the last step (after a capture).
    reallocated_now: bool,
    // The two-sided game (`evaders.policy = "learned"`, docs/model.md §9).
    /// The evaders' normalised actions for the next step, 2m numbers.
    evader_actions: Vec<f32>,
    /// `set_evader_actions` was called since the last step.
    evader_actions_given: bool,
    /// Evaders that left the field at this step (learned evaders: each one is out, caught by
    /// the wall, and the episode goes on).
    exited_now: Vec<usize>,
    /// Every evader's reward terms of the last step.
    evader_terms: Vec<EvaderRewardTerms>,
    /// Each evader's distance to its nearest pursuer before the step.
    nearest_before: Vec<f64>,
}

impl PursuitEnv {
    /// A new environment of a validated config (`ScenarioConfig::validate`, with the file's
    /// checks and messages). The environment is reset with seed 0; call `reset` to choose the
    /// episode.
    ///
    /// ```
    /// use pursuit_sim::{PursuitEnv, ScenarioConfig};
    ///
    /// let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
    /// let observations = env.reset(7);
    /// assert_eq!(observations.len(), 4);
    /// // Full throttle, no turn, for every pursuer, until the episode ends.
    /// loop {
    ///     let step = env.step(&[[1.0, 0.0]; 4]).unwrap();
    ///     if step.terminated || step.truncated {
    ///         println!("{} after {} steps", step.info.outcome.name(), env.t());
    ///         break;
    ///     }
    /// }
    /// // An invalid scenario is an error naming the key, not a panic.
    /// let mut bad = ScenarioConfig::paper(4, 2);
    /// bad.evaders.count = 5;
    /// assert!(PursuitEnv::new(bad).unwrap_err().to_string().contains("pursuers.count"));
    /// ```
    pub fn new(config: ScenarioConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self::new_validated(config))
    }

    /// `new` for a config already validated (a clone of one that built an environment).
    pub(crate) fn new_validated(config: ScenarioConfig) -> Self {
        let (n, m) = (config.n_pursuers(), config.n_evaders());
        let indexed = n >= neighbourhood::INDEXED_FROM;
        let scale = ObservationScale {
            width: config.field.width,
            height: config.field.height,
            top_speed: config.pursuers.speed_range[1].max(config.evaders.speed_range[1]),
            comm_range: config.sensing.comm_range,
            encoding: config.observation.encoding,
            evader_slots: config.observation.evader_slots,
            evader_track: config.observation.evader_track,
            curve_k: config.evader_strategy.curve_k,
            length_scale: config.observation.length_scale,
        };
        let mut env = PursuitEnv {
            pursuer_limits: Limits::of_side(&config.pursuers),
            evader_limits: Limits::of_side(&config.evaders),
            scale,
            rng: ChaCha8Rng::seed_from_u64(0),
            seed: 0,
            t: 0,
            outcome: Outcome::Running,
            pursuers: vec![UavState::default(); n],
            evaders: vec![UavState::default(); m],
            evader_active: vec![true; m],
            pursuer_active: vec![true; n],
            escaped: 0,
            plans: Vec::with_capacity(m),
            allocation: Allocation::default(),
            team_formed: vec![false; m],
            close_pairs: Vec::new(),
            close_before: Vec::new(),
            indexed,
            pursuer_grid: SpatialGrid::default(),
            evader_grid: SpatialGrid::default(),
            neighbours: vec![[neighbourhood::EMPTY; NEIGHBOURS]; n],
            nearest_other2: vec![f64::INFINITY; n],
            applied: vec![(0.0, 0.0); n + m],
            pursuer_direction: vec![(0.0, 1.0); n],
            pursuer_distance2: if indexed { Vec::new() } else { vec![0.0; n * n] },
            directions: vec![(0.0, 1.0); n + m],
            evader_requests: vec![(0.0, 0.0); m],
            near_scratch: Vec::new(),
            near_index: Vec::new(),
            member_start: Vec::new(),
            members: Vec::new(),
            distance_before: vec![0.0; n],
            shaping_target: vec![0; n],
            terms: vec![RewardTerms::default(); n],
            captured_now: Vec::with_capacity(m),
            out_now: Vec::with_capacity(n + m),
            collisions_now: 0,
            reallocated_now: false,
            evader_actions: vec![0.0; ACTION_DIM * m],
            evader_actions_given: false,
            exited_now: Vec::with_capacity(m),
            evader_terms: vec![EvaderRewardTerms::default(); m],
            nearest_before: vec![0.0; m],
            config,
        };
        env.reset_state(0);
        env
    }

    /// Pursuer ids `p0..p{n-1}` (the learning agents).
    pub fn agents(&self) -> Vec<String> {
        (0..self.n()).map(|i| AgentId::Pursuer(i).to_string()).collect()
    }

    /// Number of pursuers n.
    pub fn n(&self) -> usize {
        self.pursuers.len()
    }

    /// Number of evaders m.
    pub fn m(&self) -> usize {
        self.evaders.len()
    }

    /// Length of each pursuer's observation.
    pub fn observation_dim(&self) -> usize {
        self.config.observation_dim()
    }

    /// Length of each pursuer's action: (a_v, a_alpha), normalised.
    pub fn action_dim(&self) -> usize {
        ACTION_DIM
    }

    /// Bounds of every action component: policies output [-1, 1], scaled to the limits.
    pub fn action_bounds(&self) -> (f32, f32) {
        (-1.0, 1.0)
    }

    /// The scenario.
    pub fn config(&self) -> &ScenarioConfig {
        &self.config
    }

    /// Starts episode `seed` and returns every pursuer's observation.
    pub fn reset(&mut self, seed: u64) -> Vec<Vec<f32>> {
        self.reset_state(seed);
        let mut flat = vec![0.0; self.n() * self.observation_dim()];
        self.write_observations(&mut flat);
        flat.chunks(self.observation_dim()).map(<[f32]>::to_vec).collect()
    }

    /// Starts episode `seed` and writes the observations into `obs` (n * obs_dim floats).
    pub fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), SimError> {
        check_length("obs", self.n() * self.observation_dim(), obs.len())?;
        self.reset_state_into(seed, obs);
        Ok(())
    }

    /// Starts episode `seed` and writes the joint layout's observations (`write_joint_observations`).
    pub(crate) fn reset_joint_into(&mut self, seed: u64, out: &mut [f32]) {
        self.reset_state(seed);
        self.write_joint_observations(out);
    }

    /// `reset_into` for a buffer whose length the caller guarantees.
    pub(crate) fn reset_state_into(&mut self, seed: u64, obs: &mut [f32]) {
        self.reset_state(seed);
        self.write_observations(obs);
    }

    fn reset_state(&mut self, seed: u64) {
        self.seed = seed;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.t = 0;
        self.outcome = Outcome::Running;
        let (width, height) = (self.config.field.width, self.config.field.height);
        for p in self.pursuers.iter_mut() {
            *p = spawn(&self.config.pursuers, width, height, &mut self.rng);
        }
        for e in self.evaders.iter_mut() {
            *e = spawn(&self.config.evaders, width, height, &mut self.rng);
        }
        self.evader_active.fill(true);
        self.pursuer_active.fill(true);
        self.escaped = 0;
        self.team_formed.fill(false);
        self.plans.clear();
        for e in &self.evaders {
            let strategy = draw_strategy(&self.config, &mut self.rng);
            self.plans.push(EvaderPlan::new(strategy, e));
        }
        let pursuers: Vec<_> = self.pursuers.iter().map(|p| ([p.x, p.y], p.v)).collect();
        let evaders: Vec<_> = self.evaders.iter().map(|e| ([e.x, e.y], e.v)).collect();
        self.allocation = allocate(self.config.allocation.rule, &pursuers, &evaders);
        self.update_neighbourhood();
        self.rebuild_evader_grid();
        // The first step counts every pair it finds close as a collision.
        self.close_pairs.clear();
        heading_directions(&self.pursuers, &self.evaders, &mut self.directions);
        self.applied.fill((0.0, 0.0));
        self.terms.fill(RewardTerms::default());
        self.captured_now.clear();
        self.out_now.clear();
        self.collisions_now = 0;
        self.reallocated_now = false;
        self.evader_actions_given = false;
        self.exited_now.clear();
        self.evader_terms.fill(EvaderRewardTerms::default());
    }

    /// Writes every pursuer's observation (the global state) into `obs`, which must hold
    /// n * obs_dim floats.
    pub fn observations_into(&self, obs: &mut [f32]) -> Result<(), SimError> {
        check_length("obs", self.n() * self.observation_dim(), obs.len())?;
        self.write_observations(obs);
        Ok(())
    }

    /// Writes every pursuer's observation into `obs` (length checked by the callers).
    pub(crate) fn write_observations(&self, obs: &mut [f32]) {
        let input = ObservationInput {
            pursuers: &self.pursuers,
            evaders: &self.evaders,
            evader_active: &self.evader_active,
            target: &self.allocation.target,
            team: &self.allocation.team,
            pursuer_active: &self.pursuer_active,
            neighbours: &self.neighbours,
            evader_grid: self.indexed.then_some(&self.evader_grid),
            directions: &self.directions,
            plans: &self.plans,
        };
        write_all_observations(&input, &self.scale, obs);
    }

    /// Every evader's path from the current state as it would fly with no pursuer in the
    /// game: the states after steps 1, 2, .. (the motion of a step, on a copy of the env's
    /// random stream, in the step's evader order), each path ending at the first state
    /// outside the field or after `steps` steps. For straight and curving evaders, whose
    /// manoeuvres ignore the pursuers, these are the paths they fly until a capture (the
    /// reachability bound, `bound.rs`).
    pub(crate) fn evader_paths(&self, steps: u32) -> Vec<Vec<UavState>> {
        let (m, dt) = (self.m(), self.config.episode.dt);
        let (width, height) = (self.config.field.width, self.config.field.height);
        let inside = |s: &UavState| (0.0..=width).contains(&s.x) && (0.0..=height).contains(&s.y);
        let mut rng = self.rng.clone();
        let mut states = self.evaders.clone();
        let mut flying: Vec<bool> = (0..m).map(|j| self.evader_active[j]).collect();
        let mut paths = vec![Vec::new(); m];
        let ctx = EvaderContext {
            pursuers: &[],
            detection_radius: self.config.sensing.detection_radius,
            params: &self.config.evader_strategy,
            limits: &self.evader_limits,
            dt,
        };
        for _ in 0..steps {
            if !flying.iter().any(|&f| f) {
                break;
            }
            let requests: Vec<(f64, f64)> = (0..m)
                .map(|j| {
                    if flying[j] {
                        evader_accelerations(&self.plans[j], &states[j], &ctx, &mut rng)
                    } else {
                        (0.0, 0.0)
                    }
                })
                .collect();
            for j in 0..m {
                if !flying[j] {
                    continue;
                }
                let e = &mut states[j];
                let (_, direction) =
                    step_eq2_with_direction(e, requests[j].0, requests[j].1, &self.evader_limits, dt);
                wrapped_direction(e, direction);
                paths[j].push(*e);
                flying[j] = inside(e);
            }
        }
        paths
    }
}

/// Euclidean distance between two UAVs.
fn distance(a: &UavState, b: &UavState) -> f64 {
    ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt()
}

/// The first NaN or infinite component of `actions`, as the error naming its UAV.
fn first_non_finite(actions: &[f32], env: usize, agent: fn(usize) -> AgentId) -> Result<(), SimError> {
    match actions.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(k) => Err(SimError::NonFiniteAction {
            env,
            agent: agent(k / ACTION_DIM).to_string(),
            component: if k % ACTION_DIM == 0 { "a_v" } else { "a_alpha" },
            value: actions[k],
        }),
    }
}

fn check_length(what: &'static str, expected: usize, got: usize) -> Result<(), SimError> {
    if expected == got {
        Ok(())
    } else {
        Err(SimError::Length { what, expected, got })
    }
}

/// Wraps `uav`'s heading to (-pi, pi] and returns (sin, cos) of the wrapped heading: eq. 2's
/// own (sin, cos) when wrapping left the heading as it was (nearly always), so that the
/// observation's direction is bit for bit what evaluating it again would give.
fn wrapped_direction(uav: &mut UavState, direction: (f64, f64)) -> (f64, f64) {
    let wrapped = wrap_angle(uav.heading);
    if wrapped == uav.heading {
        direction
    } else {
        uav.heading = wrapped;
        wrapped.sin_cos()
    }
}

/// A spawn inside the field shrunk by the side's margin; heading toward the centre plus a
/// uniform deviation of at most the side's spread; speed uniform in its range.
fn spawn(side: &SideConfig, width: f64, height: f64, rng: &mut ChaCha8Rng) -> UavState {
    let margin = side.spawn_margin;
    let x = rng.random_range(margin..=width - margin);
    let y = rng.random_range(margin..=height - margin);
    let spread = side.heading_spread_deg.to_radians();
    let to_centre = (height * 0.5 - y).atan2(width * 0.5 - x);
    let heading = if spread >= PI {
        rng.random_range(-PI..PI)
    } else {
        to_centre + rng.random_range(-spread..=spread)
    };
    let [lo, hi] = side.speed_range;
    let v = if hi > lo { rng.random_range(lo..=hi) } else { lo };
    UavState { x, y, v, heading }
}

fn draw_strategy(config: &ScenarioConfig, rng: &mut ChaCha8Rng) -> EvaderStrategy {
    match config.evader_strategy.kind {
        StrategyChoice::Straight => EvaderStrategy::Straight,
        StrategyChoice::Curve => EvaderStrategy::Curve,
        StrategyChoice::Intelligent => EvaderStrategy::Intelligent,
        StrategyChoice::Mix => {
            let w = config.evader_strategy.mix_weights;
            let mut u = rng.random_range(0.0..w.iter().sum::<f64>());
            for (k, &wk) in w.iter().enumerate() {
                if u < wk {
                    return EvaderStrategy::ALL[k];
                }
                u -= wk;
            }
            EvaderStrategy::ALL[w.iter().rposition(|&x| x > 0.0).unwrap_or(0)]
        }
    }
}
