//! The evaders' manoeuvres (docs/model.md §4, eqs. 9-19): straight, curve and intelligent.
//!
//! Each returns the requested accelerations (a_v, a_alpha); the environment clips them to
//! the evaders' limits and applies eq. 2, so evaders obey the same rules as pursuers.

use crate::config::{EvaderStrategy, EvaderStrategyConfig};
use crate::dynamics::{wrap_angle, Limits, UavState};
use rand::Rng;
use std::f64::consts::FRAC_PI_2;

/// What an evader remembers of its episode: its manoeuvre and where it started.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvaderPlan {
    /// The manoeuvre drawn for this episode.
    pub strategy: EvaderStrategy,
    /// Start position (the origin of the curve's distance s).
    pub start: [f64; 2],
    /// Initial heading (the curve's axis).
    pub base_heading: f64,
}

impl EvaderPlan {
    /// The plan of an evader starting in `state` with `strategy`.
    pub fn new(strategy: EvaderStrategy, state: &UavState) -> Self {
        EvaderPlan {
            strategy,
            start: [state.x, state.y],
            base_heading: state.heading,
        }
    }
}

/// Inputs an evader reacts to besides its own state.
pub struct EvaderContext<'a> {
    /// All pursuers' states.
    pub pursuers: &'a [UavState],
    /// Detection radius of the intelligent evader (m).
    pub detection_radius: f64,
    /// Curve parameters.
    pub params: &'a EvaderStrategyConfig,
    /// The evaders' limits.
    pub limits: &'a Limits,
    /// Step length (s).
    pub dt: f64,
}

/// The requested (a_v, a_alpha) of an evader following `plan` this step.
pub fn evader_accelerations<R: Rng>(
    plan: &EvaderPlan,
    state: &UavState,
    ctx: &EvaderContext<'_>,
    rng: &mut R,
) -> (f64, f64) {
    match plan.strategy {
        EvaderStrategy::Straight => straight(ctx.limits, rng),
        EvaderStrategy::Curve => curve(plan, state, ctx),
        EvaderStrategy::Intelligent => intelligent(state, ctx).unwrap_or_else(|| straight(ctx.limits, rng)),
    }
}

/// eqs. 9-10: heading kept (a_alpha = 0), a_v drawn uniformly in the a_v range (docs/model.md §8
/// corrects the printed [-pi/6, -pi/6]).
fn straight<R: Rng>(limits: &Limits, rng: &mut R) -> (f64, f64) {
    let [lo, hi] = limits.a_v;
    let a_v = if hi > lo { rng.random_range(lo..=hi) } else { lo };
    (a_v, 0.0)
}

/// eqs. 11-15: a sinusoid about the initial heading, lateral offset k_c sin((s - m_c) / k_c)
/// at distance s along the axis, constant speed. The heading that follows the curve has slope
/// d(offset)/ds = cos((s - m_c) / k_c); a_alpha = (heading' - heading) / dt, heading' taken
/// one step ahead so the evader does not lag its path.
fn curve(plan: &EvaderPlan, state: &UavState, ctx: &EvaderContext<'_>) -> (f64, f64) {
    let (sin_b, cos_b) = plan.base_heading.sin_cos();
    let s = (state.x - plan.start[0]) * cos_b + (state.y - plan.start[1]) * sin_b;
    let s_next = s + state.v * ctx.dt;
    let k = ctx.params.curve_k;
    let slope = ((s_next - ctx.params.curve_m) / k).cos();
    let target = plan.base_heading + slope.atan();
    (0.0, wrap_angle(target - state.heading) / ctx.dt)
}

/// eqs. 16-19: with pursuers inside the detection radius, steer to the heading perpendicular
/// (+pi/2) to the line from their centroid (their mean, docs/model.md §8) to the evader, at full
/// acceleration (a_v >= 0). `None` when no pursuer is detected.
fn intelligent(state: &UavState, ctx: &EvaderContext<'_>) -> Option<(f64, f64)> {
    let r2 = ctx.detection_radius * ctx.detection_radius;
    let (mut sx, mut sy, mut count) = (0.0, 0.0, 0usize);
    for p in ctx.pursuers {
        let (dx, dy) = (p.x - state.x, p.y - state.y);
        if dx * dx + dy * dy <= r2 {
            sx += p.x;
            sy += p.y;
            count += 1;
        }
    }
    if count == 0 {
        return None;
    }
    let centroid = (sx / count as f64, sy / count as f64);
    let away = (state.y - centroid.1).atan2(state.x - centroid.0);
    let flee = away + FRAC_PI_2;
    let a_v = ctx.limits.a_v[1].max(0.0);
    Some((a_v, wrap_angle(flee - state.heading) / ctx.dt))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::step_eq2;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    fn limits() -> Limits {
        Limits {
            speed: [2.0, 5.0],
            a_v: [-1.0, 1.0],
            a_alpha: [-PI / 6.0, PI / 6.0],
        }
    }

    fn fly(strategy: EvaderStrategy, pursuers: &[UavState], steps: usize) -> Vec<UavState> {
        let params = EvaderStrategyConfig::default();
        let limits = limits();
        let ctx = EvaderContext {
            pursuers,
            detection_radius: 100.0,
            params: &params,
            limits: &limits,
            dt: 1.0,
        };
        let mut state = UavState {
            x: 0.0,
            y: 0.0,
            v: 3.0,
            heading: 0.3,
        };
        let plan = EvaderPlan {
            strategy,
            start: [0.0, 0.0],
            base_heading: 0.3,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut path = vec![state];
        for _ in 0..steps {
            let (a_v, a_alpha) = evader_accelerations(&plan, &state, &ctx, &mut rng);
            step_eq2(&mut state, a_v, a_alpha, &limits, 1.0);
            path.push(state);
        }
        path
    }

    #[test]
    fn straight_keeps_heading_and_varies_speed_within_range() {
        let path = fly(EvaderStrategy::Straight, &[], 200);
        assert!(path.iter().all(|s| s.heading == 0.3));
        assert!(path.iter().all(|s| (2.0..=5.0).contains(&s.v)));
        let distinct: std::collections::BTreeSet<u64> = path.iter().map(|s| s.v.to_bits()).collect();
        assert!(
            distinct.len() > 50,
            "speed should vary, saw {} values",
            distinct.len()
        );
    }

    #[test]
    fn curve_oscillates_about_its_axis_at_constant_speed() {
        let path = fly(EvaderStrategy::Curve, &[], 400);
        let k = EvaderStrategyConfig::default().curve_k;
        let (sin_b, cos_b) = 0.3f64.sin_cos();
        let lateral: Vec<f64> = path.iter().map(|s| -s.x * sin_b + s.y * cos_b).collect();
        assert!(path.iter().all(|s| s.v == 3.0));
        // With slope zero at s = 0 the offset k (sin(u) + 1) spans [0, 2k].
        let (lo, hi) = lateral
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &l| (lo.min(l), hi.max(l)));
        assert!(
            lo > -0.15 * k && hi < 2.15 * k,
            "offset range [{lo}, {hi}] for k = {k}"
        );
        assert!(
            hi > 1.8 * k,
            "the curve should swing out to about 2k, reached {hi}"
        );
        // It keeps coming back towards its axis: at least two returns below k/2.
        let returns = lateral
            .windows(2)
            .filter(|w| w[0] >= 0.5 * k && w[1] < 0.5 * k)
            .count();
        assert!(returns >= 2, "{returns} returns");
        // Heading deviates from the axis by at most 45 degrees (slope cos(.) in [-1, 1]).
        assert!(path
            .iter()
            .all(|s| wrap_angle(s.heading - 0.3).abs() <= PI / 4.0 + 1e-9));
    }

    #[test]
    fn intelligent_flees_perpendicular_to_pursuer_centroid_and_speeds_up() {
        // Two pursuers behind on the -x side: centroid (-50, 0), evader at origin.
        // Away = 0, flee heading = +pi/2.
        let pursuers = [
            UavState {
                x: -50.0,
                y: 20.0,
                v: 2.0,
                heading: 0.0,
            },
            UavState {
                x: -50.0,
                y: -20.0,
                v: 2.0,
                heading: 0.0,
            },
        ];
        let params = EvaderStrategyConfig::default();
        let limits = limits();
        let ctx = EvaderContext {
            pursuers: &pursuers,
            detection_radius: 100.0,
            params: &params,
            limits: &limits,
            dt: 1.0,
        };
        let state = UavState {
            x: 0.0,
            y: 0.0,
            v: 3.0,
            heading: 0.0,
        };
        let plan = EvaderPlan {
            strategy: EvaderStrategy::Intelligent,
            start: [0.0, 0.0],
            base_heading: 0.0,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (a_v, a_alpha) = evader_accelerations(&plan, &state, &ctx, &mut rng);
        assert_eq!(a_v, 1.0);
        assert!((a_alpha - PI / 2.0).abs() < 1e-12);

        // Out of range: behaves like straight (no turn).
        let far = [UavState {
            x: -500.0,
            y: 0.0,
            v: 2.0,
            heading: 0.0,
        }];
        let ctx = EvaderContext {
            pursuers: &far,
            ..ctx
        };
        let (_, a_alpha) = evader_accelerations(&plan, &state, &ctx, &mut rng);
        assert_eq!(a_alpha, 0.0);
    }

    #[test]
    fn intelligent_turns_towards_flee_heading_over_steps() {
        let pursuers = [UavState {
            x: -40.0,
            y: 0.0,
            v: 0.0,
            heading: 0.0,
        }];
        let path = fly(EvaderStrategy::Intelligent, &pursuers, 6);
        // Heading rises monotonically toward the perpendicular and speed never drops.
        for w in path.windows(2) {
            assert!(w[1].v >= w[0].v);
        }
        let away = path[3].y.atan2(path[3].x + 40.0);
        assert!(wrap_angle(path[3].heading - (away + FRAC_PI_2)).abs() < 0.6);
    }
}
