//! What the pursuers may believe about an evader's manoeuvre (docs/model.md §4), from what
//! they have seen of it: where it started, its heading then and its state now. The
//! manoeuvre family is public (eqs. 9-19) and so are the scenario's mix weights; which one a
//! given evader flies is not, and nothing here reads it.
//!
//! The three manoeuvres leave different tracks. A straight evader keeps its first heading
//! exactly and stays on the line it started on (eqs. 9-10). A curve evader is deterministic
//! (eqs. 11-15: constant speed, a heading set by its distance along the axis), so its track
//! from the origin at its speed can be replayed step by step with the same arithmetic and
//! compared. An intelligent evader flies straight until a pursuer comes within the
//! detection radius, then turns away (eqs. 16-19): it is either still on its line or on
//! neither track. The belief is the prior (the mix weights) restricted to the manoeuvres
//! the track is consistent with.

use crate::config::{EvaderStrategy, StrategyChoice};
use crate::dynamics::{step_eq2, wrap_angle, UavState};
use crate::evader::{evader_accelerations, EvaderContext, EvaderPlan};
use crate::state::StateView;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Tolerance (m, rad, m/s) of the track comparisons: replays use the env's own arithmetic,
/// so a consistent track matches to rounding.
const TRACK_TOLERANCE: f64 = 1e-6;

/// Probabilities of (straight, curve, intelligent), in `EvaderStrategy::ALL`'s order.
pub(crate) type Belief = [f64; 3];

/// The scenario's prior over the manoeuvres: one of them, or the normalised mix weights.
pub(crate) fn prior(kind: StrategyChoice, mix_weights: [f64; 3]) -> Belief {
    match kind {
        StrategyChoice::Straight => [1.0, 0.0, 0.0],
        StrategyChoice::Curve => [0.0, 1.0, 0.0],
        StrategyChoice::Intelligent => [0.0, 0.0, 1.0],
        StrategyChoice::Mix => {
            let total: f64 = mix_weights.iter().sum();
            mix_weights.map(|w| w / total)
        }
    }
}

/// The belief about active evader j of `view`; all zeros when its track fits no manoeuvre
/// the prior allows (a learned evader, say).
pub(crate) fn belief(view: &StateView<'_>, j: usize) -> Belief {
    let cfg = view.config();
    let prior = prior(cfg.evader_strategy.kind, cfg.evader_strategy.mix_weights);
    let (start, base) = view.evader_origin(j);
    let e = &view.evaders()[j];
    let on_line = on_line(e, start, base);
    let on_curve = prior[1] > 0.0 && on_curve(view, e, start, base);
    let consistent = [
        if on_line { prior[0] } else { 0.0 },
        if on_curve { prior[1] } else { 0.0 },
        // Past the first step a curve evader has turned off its line, and no reaction to
        // the pursuers keeps it on the replayed curve.
        if on_line || !on_curve { prior[2] } else { 0.0 },
    ];
    let total: f64 = consistent.iter().sum();
    if total > 0.0 {
        consistent.map(|p| p / total)
    } else {
        [0.0; 3]
    }
}

/// Still on the line it started on, at its first heading: the track of eqs. 9-10.
fn on_line(e: &UavState, start: [f64; 2], base: f64) -> bool {
    let (sin, cos) = base.sin_cos();
    let (dx, dy) = (e.x - start[0], e.y - start[1]);
    let lateral = -dx * sin + dy * cos;
    wrap_angle(e.heading - base).abs() <= TRACK_TOLERANCE
        && lateral.abs() <= TRACK_TOLERANCE * (1.0 + dx.hypot(dy))
}

/// Where a curve evader that started at `start` with heading `base` and flies at `e`'s
/// (constant) speed is after the view's t steps, replayed with the env's arithmetic, matches
/// `e`.
fn on_curve(view: &StateView<'_>, e: &UavState, start: [f64; 2], base: f64) -> bool {
    let replayed = replay_curve(view, start, base, e.v, view.t());
    (replayed.x - e.x).abs() <= TRACK_TOLERANCE
        && (replayed.y - e.y).abs() <= TRACK_TOLERANCE
        && wrap_angle(replayed.heading - e.heading).abs() <= TRACK_TOLERANCE
        && (replayed.v - e.v).abs() <= TRACK_TOLERANCE
}

/// The state of a curve evader after `steps` steps from (`start`, `base`) at speed `v`.
fn replay_curve(view: &StateView<'_>, start: [f64; 2], base: f64, v: f64, steps: u32) -> UavState {
    let mut state = UavState {
        x: start[0],
        y: start[1],
        v,
        heading: base,
    };
    let mut curve = CurveFlight::new(view, start, base);
    for _ in 0..steps {
        curve.step(&mut state);
    }
    state
}

/// A curve evader's flight (eqs. 11-15) from its origin, a step at a time with the env's own
/// arithmetic (eq. 2, then the heading wrapped): what the belief replays and the search
/// predicts with.
pub(super) struct CurveFlight<'a> {
    plan: EvaderPlan,
    ctx: EvaderContext<'a>,
    /// The curve reads neither the pursuers nor the random stream; the call wants one.
    no_draws: ChaCha8Rng,
}

impl<'a> CurveFlight<'a> {
    /// The curve of an evader that started at `start` heading `base`, in `view`'s scenario.
    pub(super) fn new(view: &StateView<'a>, start: [f64; 2], base: f64) -> Self {
        let cfg = view.config();
        CurveFlight {
            plan: EvaderPlan {
                strategy: EvaderStrategy::Curve,
                start,
                base_heading: base,
            },
            ctx: EvaderContext {
                pursuers: &[],
                detection_radius: cfg.sensing.detection_radius,
                params: &cfg.evader_strategy,
                limits: view.evader_limits(),
                dt: cfg.episode.dt,
            },
            no_draws: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// Moves `state` one step along the curve.
    pub(super) fn step(&mut self, state: &mut UavState) {
        let (a_v, a_alpha) = evader_accelerations(&self.plan, state, &self.ctx, &mut self.no_draws);
        step_eq2(state, a_v, a_alpha, self.ctx.limits, self.ctx.dt);
        state.heading = wrap_angle(state.heading);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ScenarioConfig;
    use crate::env::PursuitEnv;

    fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
    }

    /// paper-4v2 (mix 1:1:1) with the pursuers in one corner, the evaders `strategies`,
    /// started mid-field heading along +x, then `steps` steps of the pursuers flying straight.
    fn env_after(strategies: [EvaderStrategy; 2], pursuer_near: bool, steps: usize) -> PursuitEnv {
        let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
        env.reset(3);
        let corner = uav(20.0, 20.0, 1.0, 0.0);
        let mut pursuers = [corner; 4];
        if pursuer_near {
            // 60 m from the first evader's path, inside the detection radius (100 m).
            pursuers[0] = uav(220.0, 160.0, 1.0, 0.0);
        }
        let evaders = [uav(200.0, 220.0, 3.0, 0.0), uav(200.0, 380.0, 3.0, 0.0)];
        env.set_states(&pursuers, &evaders, &strategies).unwrap();
        let still = [0.0f32; 8];
        let (mut obs, mut rewards) = (vec![0.0; 4 * env.observation_dim()], vec![0.0; 4]);
        for _ in 0..steps {
            env.step_into(&still, &mut obs, &mut rewards).unwrap();
        }
        env
    }

    fn close(a: Belief, b: Belief) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn the_prior_is_the_normalised_mix_or_the_one_manoeuvre() {
        assert!(close(
            prior(StrategyChoice::Mix, [1.0, 2.0, 1.0]),
            [0.25, 0.5, 0.25]
        ));
        assert!(close(
            prior(StrategyChoice::Curve, [1.0, 2.0, 1.0]),
            [0.0, 1.0, 0.0]
        ));
    }

    #[test]
    fn a_fresh_track_is_the_prior_and_one_step_tells_a_curve_from_a_line() {
        use EvaderStrategy::*;
        let third = 1.0 / 3.0;
        let env = env_after([Straight, Curve], false, 0);
        for j in 0..2 {
            assert!(
                close(belief(&env.view(), j), [third; 3]),
                "{:?}",
                belief(&env.view(), j)
            );
        }
        for steps in [1, 5, 40] {
            let env = env_after([Straight, Curve], false, steps);
            // A straight evader (or an intelligent one that has detected no pursuer) stays on
            // its line; the curve is replayed exactly.
            assert!(
                close(belief(&env.view(), 0), [0.5, 0.0, 0.5]),
                "{steps}: {:?}",
                belief(&env.view(), 0)
            );
            assert!(
                close(belief(&env.view(), 1), [0.0, 1.0, 0.0]),
                "{steps}: {:?}",
                belief(&env.view(), 1)
            );
        }
    }

    #[test]
    fn an_intelligent_evader_that_turns_away_is_known_and_one_that_has_not_is_not() {
        use EvaderStrategy::*;
        let undetected = env_after([Intelligent, Intelligent], false, 5);
        assert!(close(belief(&undetected.view(), 0), [0.5, 0.0, 0.5]));
        let fled = env_after([Intelligent, Intelligent], true, 3);
        assert!(
            close(belief(&fled.view(), 0), [0.0, 0.0, 1.0]),
            "{:?}",
            belief(&fled.view(), 0)
        );
        // The second evader, 220 m from the pursuer, has not reacted.
        assert!(close(belief(&fled.view(), 1), [0.5, 0.0, 0.5]));
    }

    #[test]
    fn a_track_no_manoeuvre_of_the_prior_explains_is_believed_nothing() {
        use EvaderStrategy::*;
        // The scenario says straight only, but the first evader flies the curve.
        let env = env_after([Curve, Straight], false, 0);
        let mut config = env.config().clone();
        config.evader_strategy.kind = StrategyChoice::Straight;
        let mut straight_only = PursuitEnv::new(config).unwrap();
        straight_only.reset(3);
        let (p, e) = (env.view().pursuers().to_vec(), env.view().evaders().to_vec());
        straight_only.set_states(&p, &e, &[Curve, Straight]).unwrap();
        let still = [0.0f32; 8];
        let (mut obs, mut rewards) = (vec![0.0; 4 * env.observation_dim()], vec![0.0; 4]);
        for _ in 0..3 {
            straight_only.step_into(&still, &mut obs, &mut rewards).unwrap();
        }
        assert_eq!(belief(&straight_only.view(), 0), [0.0; 3]);
        assert_eq!(belief(&straight_only.view(), 1), [1.0, 0.0, 0.0]);
    }
}
