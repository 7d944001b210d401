//! The searching planner (`--policy search`): the planner's interception plans, made from a
//! belief over the evaders' manoeuvres rather than a straight-line guess, and chosen by
//! simulating the game forward in the toolkit's own dynamics (docs/model.md §10).
//!
//! Every step:
//! 1. **Belief.** Each active evader's manoeuvre is believed from its observed track
//!    (`belief.rs`: where it started, its heading then and its state now); its hidden label
//!    and its random stream are never read.
//! 2. **Predicted paths.** Each evader's most probable manoeuvre, flown forward at its mean
//!    acceleration: a curve evader's replayed sinusoid, a straight or intelligent one's line.
//! 3. **Plans.** For every pursuer and evader the earliest step at which the pursuer can be
//!    within the capture radius of the predicted path (`Reach`, turning first), and the
//!    planner's exact assignment over them: the first candidate.
//! 4. **Search.** Coordinate ascent over the pursuers: each in turn tries every evader, at
//!    its earliest point and at points further along the path (slack against the evader's
//!    speed), or lead pursuit; a candidate is scored by `SearchBudget::samples` rollouts of the
//!    game (each evader's manoeuvre drawn from its belief, the straight evader's speed drawn
//!    as eq. 10 draws it, the intelligent one reacting to the simulated pursuers; the same
//!    draws for every candidate), counting the evaders caught before the episode would end
//!    (under the paper's rule any exit ends it), earlier catches a little better. The best is kept.
//! 5. Each pursuer flies toward its chosen point with the scripted steering.
//!
//! **At swarm size** (more active evaders or pursuers than the planner's `CANDIDATES`) the search plans
//! locally, so that a step costs about what n small searches cost, not one search over every
//! pair: each pursuer plans interceptions of its `CANDIDATES` nearest evaders only (as the
//! planner does), its alternatives are its `LOCAL_ALTERNATIVES` nearest evaders, and a
//! candidate is scored by rollouts of the sub-team it touches alone: those evaders, the
//! pursuer, and the pursuers whose current aim is one of them (`LocalBudget`). Exits follow
//! the scenario's rule in every rollout (under the swarm rule a UAV that leaves is out, the
//! rollout goes on).
//!
//! `Search::oracle` (`--policy search-oracle`) is the same search told every evader's hidden
//! manoeuvre: a reference for what the belief costs, labelled as such, never a teacher.
//! `Search::belief_planner` (`--policy belief-planner`) stops after step 3: the planner's
//! exact assignment on the believed paths, no rollouts, deterministic. It splits what the
//! search gains into what the belief brings and what the rollouts add, and is a teacher
//! whose choices do not change from one step to the next on sampled scores.
//!
//! The policy keeps no memory between steps: its random draws are seeded from its own seed
//! and the state it acts on, so it flies the same whichever env or order it is called in.

use super::belief::{belief, Belief, CurveFlight};
use super::planner::{soonest_assignment, CANDIDATES};
use crate::config::EvaderStrategy;
use crate::config::ScenarioConfig;
use crate::dynamics::{step_eq2, wrap_angle, UavState};
use crate::evader::EvaderPlan;
use crate::geometry::{interception_point, Reach};
use crate::policy::Policy;
use crate::seed::derive_seed;
use crate::state::StateView;
use crate::steering::fly_toward;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a catch at rollout step k is worth: 1 - CATCH_DELAY * k, so a sooner catch wins a tie.
const CATCH_DELAY: f64 = 1e-4;

/// How much simulation the search spends on each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchBudget {
    /// Rollouts per candidate.
    pub samples: usize,
    /// Steps per rollout (at most those left in the episode).
    pub horizon: usize,
    /// Steps past a pair's earliest interception tried as later aim points.
    pub slack: [usize; 2],
    /// Rounds of the coordinate ascent over the pursuers.
    pub sweeps: usize,
}

impl Default for SearchBudget {
    /// The budget `--policy search` uses: 500 mix episodes of paper-4v2 within 2 minutes on
    /// one core (docs/results.md, "The searching planner").
    fn default() -> Self {
        SearchBudget {
            samples: 6,
            horizon: 120,
            slack: [8, 20],
            sweeps: 1,
        }
    }
}

/// The longest an episode of the search may be expected to take before an evaluation refuses
/// to start it (seconds, on one core of the machine docs/results.md names).
pub const MAX_EPISODE_SECONDS: f64 = 900.0;

/// Seconds per UAV-step of a rollout, measured: 64 vs 32 at the local budget, about 25 ms a
/// step for about 100 000 rollout UAV-steps (docs/results.md, "Swarms").
const SECONDS_PER_ROLLOUT_UAV_STEP: f64 = 2.5e-7;

/// Where one pursuer flies in a candidate plan.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Aim {
    /// Toward step `k` of active evader `e`'s predicted path.
    Point { e: usize, k: usize },
    /// Lead pursuit of active evader `e`.
    Lead { e: usize },
}

/// The searching planner; see the module doc.
#[derive(Debug, Clone)]
pub struct Search {
    seed: u64,
    budget: SearchBudget,
    /// Told every evader's manoeuvre instead of believing it from the track: a reference
    /// for what the belief costs, not a policy the pursuers could fly (`search-oracle`).
    oracle: bool,
}

impl Search {
    /// A search whose rollouts draw from streams derived from `seed`, with the default budget.
    pub fn new(seed: u64) -> Self {
        Search::with_budget(seed, SearchBudget::default())
    }

    /// A search with `budget`.
    pub fn with_budget(seed: u64, budget: SearchBudget) -> Self {
        Search {
            seed,
            budget,
            oracle: false,
        }
    }

    /// The search's first candidate alone (no sweeps, so no rollouts): the planner's
    /// assignment on the believed paths.
    pub fn belief_planner() -> Self {
        Search::with_budget(
            0,
            SearchBudget {
                sweeps: 0,
                ..SearchBudget::default()
            },
        )
    }

    /// The reference variant that reads every evader's hidden manoeuvre (its belief is
    /// certain); the same search otherwise. Not a policy the pursuers could fly.
    pub fn oracle(seed: u64) -> Self {
        Search {
            oracle: true,
            ..Search::new(seed)
        }
    }
}

/// One step's problem: the active evaders, their beliefs and predicted paths, and each
/// pursuer's earliest interception of each.
struct Problem<'v, 'a> {
    view: &'v StateView<'a>,
    /// Indices of the active evaders.
    active: Vec<usize>,
    beliefs: Vec<Belief>,
    /// paths[k][s]: active evader k's predicted position s steps from now, up to its exit.
    paths: Vec<Vec<[f64; 2]>>,
    /// earliest[i][k]: pursuer i's earliest step on active evader k's path, if any.
    earliest: Vec<Vec<Option<usize>>>,
}

/// Whether the search plans `scenario` locally (the module doc's "At swarm size").
fn plans_locally(scenario: &ScenarioConfig) -> bool {
    scenario.evaders.count > CANDIDATES || scenario.pursuers.count > CANDIDATES
}

impl Search {
    /// The expected seconds of one whole episode of `scenario` (at its step limit), from the
    /// rollouts a step runs: the whole search tries every pursuer at every evader's aims and
    /// simulates both teams, the local one every `stride`-th pursuer at its nearest evaders'
    /// aims with its sub-team (about two pursuers per evader).
    pub fn expected_episode_seconds(&self, scenario: &ScenarioConfig) -> f64 {
        let (n, m) = (scenario.pursuers.count as f64, scenario.evaders.count as f64);
        let steps = scenario.episode.max_steps as f64;
        if self.budget.sweeps == 0 {
            return 0.0;
        }
        let per_step = if plans_locally(scenario) {
            let local = LocalBudget::default();
            let near = (LOCAL_ALTERNATIVES + 1) as f64;
            let team = near * (1.0 + 2.0 * (n / m).max(1.0));
            n / local.stride.max(1) as f64 * (near + 1.0) * local.samples as f64 * local.horizon as f64 * team
        } else {
            let aims = m * (self.budget.slack.len() as f64 + 2.0);
            n * aims
                * self.budget.sweeps as f64
                * self.budget.samples as f64
                * self.budget.horizon as f64
                * (n + m)
        };
        per_step * steps * SECONDS_PER_ROLLOUT_UAV_STEP
    }
}

impl Policy for Search {
    fn check_budget(&self, scenario: &ScenarioConfig) -> Result<(), String> {
        let seconds = self.expected_episode_seconds(scenario);
        if seconds > MAX_EPISODE_SECONDS {
            let local = LocalBudget::default();
            let (samples, horizon) = match plans_locally(scenario) {
                true => (local.samples, local.horizon),
                false => (self.budget.samples, self.budget.horizon),
            };
            return Err(format!(
                "the search's budget ({samples} rollouts per candidate, {horizon} steps each, at swarm size 1 in {} \
                 pursuers searching a step) would take about {seconds:.0} s per episode of a {} vs {} scenario with {} \
                 steps, above the {MAX_EPISODE_SECONDS:.0} s it may; fly `planner` or `belief-planner` there",
                local.stride,
                scenario.pursuers.count,
                scenario.evaders.count,
                scenario.episode.max_steps,
            ));
        }
        Ok(())
    }

    fn act(&mut self, view: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
        let cfg = view.config();
        let active: Vec<usize> = (0..view.evaders().len())
            .filter(|&j| view.evader_active()[j])
            .collect();
        if active.is_empty() {
            let centre = [cfg.field.width * 0.5, cfg.field.height * 0.5];
            return fly_toward(view, actions, |_| centre);
        }
        // A swarm: more evaders or more pursuers than the planner plans for in full.
        if plans_locally(view.config()) {
            return self.act_local(view, active, actions);
        }
        let problem = Problem::new(view, active, self.oracle, None);
        let base = problem.assignment();
        if self.budget.sweeps == 0 {
            return fly_toward(view, actions, |i| problem.aim_point(base[i], &view.pursuers()[i]));
        }
        let samples = problem.samples(self.budget.samples, derive_seed(self.seed, state_key(view)));
        let score = |aims: &[Aim]| -> f64 {
            samples
                .iter()
                .map(|(plans, seed)| problem.rollout(aims, plans, *seed, self.budget.horizon))
                .sum::<f64>()
        };
        let mut best = base.clone();
        let mut best_score = score(&best);
        for _ in 0..self.budget.sweeps {
            let mut improved = false;
            for i in 0..best.len() {
                for aim in problem.alternatives(i, self.budget.slack) {
                    if aim == best[i] {
                        continue;
                    }
                    let mut candidate = best.clone();
                    candidate[i] = aim;
                    let s = score(&candidate);
                    if s > best_score + 1e-9 {
                        best = candidate;
                        best_score = s;
                        improved = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
        fly_toward(view, actions, |i| problem.aim_point(best[i], &view.pursuers()[i]));
    }
}

impl<'v, 'a> Problem<'v, 'a> {
    /// The step's problem. `local`: plan only each pursuer's `CANDIDATES` nearest evaders,
    /// on paths of at most that many steps (the swarm search); else every pair.
    fn new(view: &'v StateView<'a>, active: Vec<usize>, oracle: bool, local: Option<usize>) -> Self {
        let cfg = view.config();
        let dt = cfg.episode.dt;
        let remaining = cfg.episode.max_steps.saturating_sub(view.t()).max(1) as usize;
        let horizon = local.map_or(remaining, |cap| remaining.min(cap));
        let beliefs: Vec<Belief> = active
            .iter()
            .map(|&j| match oracle {
                // The hidden label, read only by the labelled reference variant.
                true => EvaderStrategy::ALL.map(|s| if s == view.plans[j].strategy { 1.0 } else { 0.0 }),
                false => belief(view, j),
            })
            .collect();
        let paths: Vec<Vec<[f64; 2]>> = active
            .iter()
            .zip(&beliefs)
            .map(|(&j, b)| predicted_path(view, j, most_probable(b), horizon))
            .collect();
        let limits = view.pursuer_limits();
        let radius = cfg.sensing.capture_radius;
        let evader_top = view.evader_limits().speed[1];
        let earliest = view
            .pursuers()
            .iter()
            .map(|p| {
                let reach = Reach::new(p, limits.speed[1], limits.a_v[1], limits.a_alpha[1], dt, horizon);
                let Some(_) = local else {
                    return paths
                        .iter()
                        .map(|path| (1..path.len()).find(|&s| reach.can_reach(path[s], s, radius, true)))
                        .collect();
                };
                let mut row = vec![None; paths.len()];
                for k in nearest_of(p, &active, view.evaders(), CANDIDATES) {
                    let path = &paths[k];
                    // No step before `first` can make it: the gap closes by at most both top
                    // speeds per step (less one step for rounding).
                    let gap = (path[0][0] - p.x).hypot(path[0][1] - p.y) - radius;
                    let closing = (limits.speed[1] + evader_top) * dt;
                    let first = if gap > 0.0 && closing > 0.0 {
                        ((gap / closing).floor() as usize).saturating_sub(1).max(1)
                    } else {
                        1
                    };
                    row[k] = (first..path.len()).find(|&s| reach.can_reach(path[s], s, radius, true));
                }
                row
            })
            .collect();
        Problem {
            view,
            active,
            beliefs,
            paths,
            earliest,
        }
    }

    /// The planner's assignment on the predicted paths: as many evaders as possible get a
    /// pursuer that can reach them, soonest first; the rest chase by lead pursuit.
    fn assignment(&self) -> Vec<Aim> {
        soonest_assignment(
            self.view.pursuers(),
            self.view.pursuer_active(),
            self.view.evaders(),
            &self.active,
            |i, k| self.earliest[i][k],
        )
        .into_iter()
        .enumerate()
        .map(|(i, k)| match self.earliest[i][k] {
            Some(s) => Aim::Point { e: k, k: s },
            None => Aim::Lead { e: k },
        })
        .collect()
    }

    /// Pursuer i's other aims: every evader at its earliest point and `slack` steps later
    /// (while the path lasts), or by lead pursuit.
    fn alternatives(&self, i: usize, slack: [usize; 2]) -> Vec<Aim> {
        let mut aims = Vec::new();
        for (k, path) in self.paths.iter().enumerate() {
            if let Some(s) = self.earliest[i][k] {
                aims.push(Aim::Point { e: k, k: s });
                for extra in slack {
                    if s + extra < path.len() {
                        aims.push(Aim::Point { e: k, k: s + extra });
                    }
                }
            }
            aims.push(Aim::Lead { e: k });
        }
        aims
    }

    /// The point pursuer `p` flies toward under `aim`.
    fn aim_point(&self, aim: Aim, p: &UavState) -> [f64; 2] {
        match aim {
            Aim::Point { e, k } => self.paths[e][k],
            Aim::Lead { e } => {
                let top_speed = self.view.pursuer_limits().speed[1];
                interception_point(p, top_speed, &self.view.evaders()[self.active[e]])
            }
        }
    }

    /// `count` draws of every active evader's manoeuvre from its belief (a constant-velocity
    /// straight flight where the track fits none), each with the seed of its rollout's own
    /// random stream.
    fn samples(&self, count: usize, seed: u64) -> Vec<(Vec<EvaderPlan>, u64)> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..count)
            .map(|_| {
                let plans = self
                    .active
                    .iter()
                    .zip(&self.beliefs)
                    .map(|(&j, b)| {
                        let (start, base) = self.view.evader_origin(j);
                        let strategy = draw(b, rng.random::<f64>());
                        EvaderPlan {
                            strategy,
                            start,
                            base_heading: base,
                        }
                    })
                    .collect();
                (plans, rng.random::<u64>())
            })
            .collect()
    }

    /// The game simulated forward from the view for up to `horizon` steps with every
    /// pursuer flying `aims` (lead pursuit of its evader once its planned step has passed, of
    /// the nearest one once it is caught) and every active evader flying `plans`: the catches,
    /// each worth 1 - CATCH_DELAY * (its step), until an exit (under the paper's rule), the
    /// step limit or the last catch. The whole team's [`Problem::rollout_team`].
    fn rollout(&self, aims: &[Aim], plans: &[EvaderPlan], seed: u64, horizon: usize) -> f64 {
        let team: Vec<usize> = (0..self.view.pursuers().len()).collect();
        let evs: Vec<usize> = (0..self.active.len()).collect();
        self.rollout_team(&team, &evs, aims, plans, seed, horizon)
    }
}

/// The manoeuvre with the highest probability (straight on a tie or an empty belief).
fn most_probable(b: &Belief) -> Option<EvaderStrategy> {
    let (k, p) = b
        .iter()
        .enumerate()
        .fold((0, 0.0), |best, (k, &p)| if p > best.1 { (k, p) } else { best });
    (p > 0.0).then_some(EvaderStrategy::ALL[k])
}

/// The manoeuvre of belief `b` at the cumulative probability `u` in [0, 1); straight for an
/// empty belief (the track fits none: fly on at its velocity).
fn draw(b: &Belief, u: f64) -> EvaderStrategy {
    let mut total = 0.0;
    for (k, &p) in b.iter().enumerate() {
        total += p;
        if p > 0.0 && u < total {
            return EvaderStrategy::ALL[k];
        }
    }
    EvaderStrategy::Straight
}

/// Evader j's positions from now until it would leave the field, at most `steps` ahead,
/// flying `strategy` at its mean acceleration: a curve replayed, anything else (straight,
/// intelligent before it detects a pursuer, or a track that fits none) on at its heading.
fn predicted_path(
    view: &StateView<'_>,
    j: usize,
    strategy: Option<EvaderStrategy>,
    steps: usize,
) -> Vec<[f64; 2]> {
    let cfg = view.config();
    let (width, height) = (cfg.field.width, cfg.field.height);
    let limits = view.evader_limits();
    let dt = cfg.episode.dt;
    let mut e = view.evaders()[j];
    let mut path = Vec::with_capacity(steps + 1);
    path.push([e.x, e.y]);
    let (start, base) = view.evader_origin(j);
    let mut curve = (strategy == Some(EvaderStrategy::Curve)).then(|| CurveFlight::new(view, start, base));
    let mean_a_v = 0.5 * (limits.a_v[0] + limits.a_v[1]);
    for _ in 0..steps {
        match &mut curve {
            Some(curve) => curve.step(&mut e),
            None => {
                step_eq2(&mut e, mean_a_v, 0.0, limits, dt);
                e.heading = wrap_angle(e.heading);
            }
        }
        if !(0.0..=width).contains(&e.x) || !(0.0..=height).contains(&e.y) {
            break;
        }
        path.push([e.x, e.y]);
    }
    path
}

/// A key of the state a step acts on, so that the same state gives the same draws.
fn state_key(view: &StateView<'_>) -> u64 {
    let mut key = derive_seed(view.t() as u64, 0);
    for s in view.pursuers().iter().chain(view.evaders()) {
        for value in [s.x, s.y, s.v, s.heading] {
            key = derive_seed(key, value.to_bits());
        }
    }
    key
}

mod local;
#[cfg(test)]
mod tests;

use local::nearest_of;
pub use local::{LocalBudget, LOCAL_ALTERNATIVES};
