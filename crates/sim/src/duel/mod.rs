//! The two-sided game (docs/model.md §9, `evaders.policy = "learned"`), in one place: what a
//! learned evader observes and what it earns (here), its `[duel]` settings ([`config`]), and
//! the env's two-sided API, the evaders' actions and the joint layout (`env_api.rs`, a part of
//! the env's module for its private state). The step's rules (an exit is a catch, the evaders
//! win by lasting to the step limit) are the env's, beside the one-sided ones; both games'
//! evaluation is `evaluation/`.

pub mod config;

use crate::config::ScenarioConfig;
use crate::dynamics::{wrap_angle, Limits, UavState};
use config::DuelConfig;
use serde::Serialize;

/// The terms of one evader's reward for one step; `total()` is the reward.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct EvaderRewardTerms {
    /// `duel.survive_reward` when the evader ends the step still in the game.
    pub survive: f64,
    /// `-duel.capture_penalty` at the step it is captured.
    pub capture: f64,
    /// `-duel.exit_penalty` at the step it leaves the field.
    pub exit: f64,
    /// `duel.distance_weight` times the growth of its distance to the nearest pursuer.
    pub distance: f64,
}

impl EvaderRewardTerms {
    /// The evader's reward: the sum of its terms.
    pub fn total(&self) -> f64 {
        self.survive + self.capture + self.exit + self.distance
    }
}

/// What happened to one evader in a step, as the reward reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EvaderStepEvents {
    /// In the game before the step.
    pub was_active: bool,
    /// Captured at this step.
    pub captured: bool,
    /// Left the field at this step (and was not captured in it).
    pub exited: bool,
    /// Distance to the nearest pursuer before and after the step (m).
    pub nearest_before: f64,
    pub nearest_after: f64,
}

/// One evader's reward terms for one step (docs/model.md §9). An evader out of the game
/// earns nothing.
pub(crate) fn evader_reward(cfg: &DuelConfig, events: &EvaderStepEvents) -> EvaderRewardTerms {
    if !events.was_active {
        return EvaderRewardTerms::default();
    }
    let mut terms = EvaderRewardTerms {
        distance: cfg.distance_weight * (events.nearest_after - events.nearest_before),
        ..EvaderRewardTerms::default()
    };
    if events.captured {
        terms.capture = -cfg.capture_penalty;
    } else if events.exited {
        terms.exit = -cfg.exit_penalty;
    } else {
        terms.survive = cfg.survive_reward;
    }
    terms
}

/// The wall shield (docs/model.md §9): when the evader is within `margin` of a wall and the
/// heading its request would give it has a component towards that wall, the turn is replaced
/// by the full turn towards the field's centre, and the speed request stands unless the
/// evader already flies towards the wall (then the full deceleration). Inside the margin an
/// evader can so fly along a wall but never turn towards it, and one that enters the margin
/// flying out turns back at its full rate. A shield over the learner's actions (Alshiekh et
/// al., AAAI 2018) rather than a penalty: the two-sided learners did not learn the wall from
/// the exit penalty alone (docs/experiments.md).
pub(crate) fn wall_shield(
    e: &UavState,
    request: (f64, f64),
    limits: &Limits,
    (width, height): (f64, f64),
    (margin, dt): (f64, f64),
) -> (f64, f64) {
    if margin <= 0.0 {
        return request;
    }
    // Whether a heading has a component towards a wall within the margin.
    let towards_near_wall = |heading: f64| {
        let (sin, cos) = heading.sin_cos();
        [(e.x, -cos), (width - e.x, cos), (e.y, -sin), (height - e.y, sin)]
            .iter()
            .any(|&(d, towards)| d < margin && towards > 0.0)
    };
    let turn = request.1.clamp(limits.a_alpha[0], limits.a_alpha[1]);
    if !towards_near_wall(e.heading + turn * dt) {
        return request;
    }
    let to_centre = (0.5 * height - e.y).atan2(0.5 * width - e.x);
    let towards_centre = if wrap_angle(to_centre - e.heading) >= 0.0 {
        limits.a_alpha[1]
    } else {
        limits.a_alpha[0]
    };
    // Flying out already: also the full deceleration, for the tightest turn.
    let flying_out = towards_near_wall(e.heading);
    (if flying_out { limits.a_v[0] } else { request.0 }, towards_centre)
}

/// Distance from `e` to the nearest pursuer (m).
pub(crate) fn nearest_pursuer(e: &UavState, pursuers: &[UavState]) -> f64 {
    pursuers
        .iter()
        .map(|p| ((p.x - e.x).powi(2) + (p.y - e.y).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min)
}

impl ScenarioConfig {
    /// Agents of the joint layout: the n pursuers, then the m evaders when they are learned.
    pub fn joint_agents(&self) -> usize {
        self.n_pursuers()
            + if self.learned_evaders() {
                self.n_evaders()
            } else {
                0
            }
    }

    /// Width of a joint-layout row: the pursuers' observation length, or with learned
    /// evaders the longer of it and the evaders' (shorter rows are zero-padded).
    pub fn joint_observation_dim(&self) -> usize {
        if self.learned_evaders() {
            self.observation_dim()
                .max(evader_observation_dim(self.n_pursuers(), self.n_evaders()))
        } else {
            self.observation_dim()
        }
    }

    /// Each joint-layout agent's team: 0 for the pursuers, 1 for learned evaders.
    pub fn agent_sides(&self) -> Vec<usize> {
        let mut sides = vec![0; self.n_pursuers()];
        if self.learned_evaders() {
            sides.extend(std::iter::repeat_n(1, self.n_evaders()));
        }
        sides
    }
}

/// Features of the evader itself.
const OWN: usize = 5;
/// Features per pursuer.
const PER_PURSUER: usize = 5;
/// Features per other evader.
const PER_EVADER: usize = 3;

/// Length of a learned evader's observation with n pursuers and m evaders.
pub fn evader_observation_dim(n: usize, m: usize) -> usize {
    OWN + PER_PURSUER * n + PER_EVADER * (m - 1)
}

/// What the evader observations are measured against.
pub(crate) struct EvaderFrame {
    pub width: f64,
    pub height: f64,
    /// The faster side's top speed (m/s).
    pub top_speed: f64,
}

/// Writes evader `j`'s observation into `out` (docs/model.md §9), world frame, normalised:
/// its own x/W, y/H, v/v_max, sin and cos of its heading; then every pursuer, nearest
/// first: dx/W, dy/H, its velocity's components over v_max, its distance over W; then every
/// other evader in index order: dx/W, dy/H, 1 if still in the game else 0.
pub(crate) fn write_evader_observation(
    frame: &EvaderFrame,
    j: usize,
    pursuers: &[UavState],
    evaders: &[UavState],
    active: &[bool],
    out: &mut [f32],
) {
    let e = &evaders[j];
    let (w, h, v) = (frame.width, frame.height, frame.top_speed);
    out[..OWN].copy_from_slice(&[
        (e.x / w) as f32,
        (e.y / h) as f32,
        (e.v / v) as f32,
        e.heading.sin() as f32,
        e.heading.cos() as f32,
    ]);
    let mut order: Vec<(f64, usize)> = pursuers
        .iter()
        .enumerate()
        .map(|(i, p)| ((p.x - e.x).powi(2) + (p.y - e.y).powi(2), i))
        .collect();
    // Ties keep index order, so the observation is a function of the state alone.
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (slot, &(d2, i)) in order.iter().enumerate() {
        let p = &pursuers[i];
        let at = OWN + slot * PER_PURSUER;
        out[at..at + PER_PURSUER].copy_from_slice(&[
            ((p.x - e.x) / w) as f32,
            ((p.y - e.y) / h) as f32,
            (p.v * p.heading.cos() / v) as f32,
            (p.v * p.heading.sin() / v) as f32,
            (d2.sqrt() / w) as f32,
        ]);
    }
    let mut at = OWN + PER_PURSUER * pursuers.len();
    for (k, other) in evaders.iter().enumerate().filter(|&(k, _)| k != j) {
        out[at..at + PER_EVADER].copy_from_slice(&[
            ((other.x - e.x) / w) as f32,
            ((other.y - e.y) / h) as f32,
            if active[k] { 1.0 } else { 0.0 },
        ]);
        at += PER_EVADER;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> DuelConfig {
        DuelConfig {
            survive_reward: 0.5,
            capture_penalty: 7.0,
            exit_penalty: 3.0,
            distance_weight: 0.25,
            wall_margin: 40.0,
        }
    }

    fn events(captured: bool, exited: bool) -> EvaderStepEvents {
        EvaderStepEvents {
            was_active: true,
            captured,
            exited,
            nearest_before: 100.0,
            nearest_after: 104.0,
        }
    }

    #[test]
    fn each_term_by_hand() {
        // Survived and gained 4 m from the nearest pursuer: 0.5 + 0.25 * 4.
        let t = evader_reward(&cfg(), &events(false, false));
        assert_eq!((t.survive, t.capture, t.exit, t.distance), (0.5, 0.0, 0.0, 1.0));
        assert_eq!(t.total(), 1.5);
        // Captured: the penalty, no survival, the distance term still counts.
        let t = evader_reward(&cfg(), &events(true, false));
        assert_eq!((t.survive, t.capture, t.exit, t.distance), (0.0, -7.0, 0.0, 1.0));
        // Left the field: the exit penalty.
        let t = evader_reward(&cfg(), &events(false, true));
        assert_eq!((t.survive, t.capture, t.exit, t.distance), (0.0, 0.0, -3.0, 1.0));
        // Out of the game already: nothing.
        let gone = EvaderStepEvents {
            was_active: false,
            ..events(true, true)
        };
        assert_eq!(evader_reward(&cfg(), &gone), EvaderRewardTerms::default());
    }

    #[test]
    fn the_observation_sorts_pursuers_nearest_first() {
        let frame = EvaderFrame {
            width: 100.0,
            height: 200.0,
            top_speed: 5.0,
        };
        let at = |x, y, v, heading| UavState { x, y, v, heading };
        let pursuers = [
            at(50.0, 0.0, 2.0, 0.0),
            at(20.0, 20.0, 1.0, std::f64::consts::FRAC_PI_2),
        ];
        let evaders = [at(10.0, 20.0, 5.0, 0.0), at(60.0, 120.0, 3.0, 1.0)];
        let mut out = vec![f32::NAN; evader_observation_dim(2, 2)];
        write_evader_observation(&frame, 0, &pursuers, &evaders, &[true, false], &mut out);
        let expected = [
            0.1,
            0.1,
            1.0,
            0.0,
            1.0, // own
            0.1,
            0.0,
            0.0,
            0.2,
            0.1, // pursuer 1, 10 m away, flying +y at 1 m/s
            0.4,
            -0.1,
            0.4,
            0.0,
            0.447_213_6, // pursuer 0, sqrt(40^2 + 20^2) m away
            0.5,
            0.5,
            0.0, // evader 1, out of the game
        ];
        assert_eq!(out.len(), expected.len());
        for (k, (a, b)) in out.iter().zip(expected).enumerate() {
            assert!((a - b).abs() < 1e-6, "feature {k}: {a} against {b}");
        }
    }
}
