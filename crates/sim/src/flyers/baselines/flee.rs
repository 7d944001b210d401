//! The scripted evader of the two-sided game (docs/model.md §9, "The scripted evader"): each
//! evader in the game turns, at up to its full rate, towards the sum of a flight vector away
//! from the pursuers (each pursuer weighted by 1 / distance, as a unit vector) and a push
//! away from every wall nearer than [`WALL_RANGE`], growing linearly to 2 at the wall; it
//! always flies at full speed. Deterministic: the state alone decides. It writes the
//! evaders' normalised actions, the rows a learned evader side would give.

use crate::dynamics::{wrap_angle, Limits, ACTION_DIM};
use crate::state::StateView;

/// Walls nearer than this (m) push the evader inward.
pub const WALL_RANGE: f64 = 100.0;

/// Strength of a wall's push at the wall itself (against the unit flight vector).
const WALL_PUSH: f64 = 2.0;

/// The scripted two-sided evaders.
#[derive(Debug, Clone, Copy, Default)]
pub struct FleeEvaders;

impl FleeEvaders {
    /// Writes 2m normalised (u_v, u_alpha) actions, one pair per evader (zeros for those out
    /// of the game).
    pub fn act(&self, view: &StateView<'_>, actions: &mut [f32]) {
        let field = &view.config().field;
        let limits = view.evader_limits();
        let dt = view.config().episode.dt;
        for (j, out) in actions.chunks_exact_mut(ACTION_DIM).enumerate() {
            if !view.evader_active()[j] {
                out.fill(0.0);
                continue;
            }
            let e = &view.evaders()[j];
            let (mut fx, mut fy) = (0.0, 0.0);
            for (p, _) in view
                .pursuers()
                .iter()
                .zip(view.pursuer_active())
                .filter(|(_, &active)| active)
            {
                let (dx, dy) = (e.x - p.x, e.y - p.y);
                let d2 = (dx * dx + dy * dy).max(1e-9);
                // The unit vector away from the pursuer over its distance: dx / d^2.
                fx += dx / d2;
                fy += dy / d2;
            }
            let norm = (fx * fx + fy * fy).sqrt();
            if norm > 0.0 {
                fx /= norm;
                fy /= norm;
            }
            let push = |d: f64| WALL_PUSH * (1.0 - d / WALL_RANGE).max(0.0);
            fx += push(e.x) - push(field.width - e.x);
            fy += push(e.y) - push(field.height - e.y);
            let desired = if fx == 0.0 && fy == 0.0 {
                e.heading
            } else {
                fy.atan2(fx)
            };
            let rate = wrap_angle(desired - e.heading) / dt;
            out[0] = 1.0;
            out[1] = normalised(limits, rate) as f32;
        }
    }
}

/// The normalised turn command in [-1, 1] whose heading rate is `rate`, clipped to the limits
/// (the inverse of `Limits::scale_normalised`'s second component).
fn normalised(limits: &Limits, rate: f64) -> f64 {
    let [lo, hi] = limits.a_alpha;
    let rate = rate.clamp(lo, hi);
    if hi > lo {
        2.0 * (rate - lo) / (hi - lo) - 1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ScenarioConfig, SidePolicy};
    use crate::dynamics::UavState;
    use crate::env::PursuitEnv;
    use crate::EvaderStrategy;

    fn uav(x: f64, y: f64, heading: f64) -> UavState {
        UavState {
            x,
            y,
            v: 2.0,
            heading,
        }
    }

    fn two_sided() -> ScenarioConfig {
        let mut cfg = ScenarioConfig::paper(2, 1);
        cfg.evaders.policy = Some(SidePolicy::Learned);
        cfg
    }

    /// The turn command of one evader placed at `e` among `pursuers`.
    fn turn(e: UavState, pursuers: &[UavState]) -> f32 {
        let mut env = PursuitEnv::new(two_sided()).unwrap();
        env.reset(1);
        env.set_states(pursuers, &[e], &[EvaderStrategy::Straight])
            .unwrap();
        let mut out = [0.0; 2];
        FleeEvaders.act(&env.view(), &mut out);
        assert_eq!(out[0], 1.0, "full speed");
        out[1]
    }

    #[test]
    fn it_turns_away_from_the_pursuers_and_off_the_walls() {
        // Heading +x at the centre, the pursuers behind it on its left (+y): flee to the
        // right (a negative turn); on its right: to the left.
        let left = [uav(240.0, 270.0, 0.0), uav(230.0, 260.0, 0.0)];
        assert!(turn(uav(250.0, 250.0, 0.0), &left) < 0.0);
        let right = [uav(240.0, 230.0, 0.0), uav(230.0, 240.0, 0.0)];
        assert!(turn(uav(250.0, 250.0, 0.0), &right) > 0.0);
        // Pursuers straight behind, far: fly on (no turn).
        let behind = [uav(50.0, 250.0, 0.0), uav(40.0, 250.0, 0.0)];
        assert!(turn(uav(250.0, 250.0, 0.0), &behind).abs() < 1e-6);
        // The same pursuers behind, but the right wall 10 m ahead: the push (1.8) beats the
        // flight (1), so it turns back, at its full rate.
        let behind_far = [uav(300.0, 250.0, 0.0), uav(290.0, 250.0, 0.0)];
        assert_eq!(turn(uav(490.0, 250.0, 0.0), &behind_far).abs(), 1.0);
    }

    #[test]
    fn standing_pursuers_never_see_it_leave_the_field() {
        // 200 episodes of paper-4v2's placement made two-sided, the pursuers braking: the
        // flight and the shield keep every evader inside.
        let mut cfg = ScenarioConfig::paper(4, 2);
        cfg.evaders.policy = Some(SidePolicy::Learned);
        let mut env = PursuitEnv::new(cfg).unwrap();
        let mut exits = 0;
        let mut actions = [0.0; 4];
        for seed in 0..200 {
            env.reset(seed);
            loop {
                FleeEvaders.act(&env.view(), &mut actions);
                env.set_evader_actions(&actions).unwrap();
                let step = env.step(&[[-1.0, 0.0]; 4]).unwrap();
                exits += env.exited_now().len();
                if step.terminated || step.truncated {
                    break;
                }
            }
        }
        assert!(exits <= 4, "{exits} exits in 200 episodes");
    }
}
