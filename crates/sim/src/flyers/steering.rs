//! The scripted pursuers' steering: full speed toward an aim kept inside the field, turning
//! back toward the centre near an edge, as normalised actions. The baselines (`baselines/`)
//! fly with it; it knows no policy.

use crate::dynamics::wrap_angle;
use crate::dynamics::ACTION_DIM;
use crate::geometry::{heading_out_soon, interception_point};
use crate::state::StateView;

/// Full speed toward the interception point of the evader `target(i)` picks for pursuer i,
/// or the field's centre when it picks none.
pub(crate) fn lead_pursuit(
    state: &StateView<'_>,
    actions: &mut [f32],
    mut target: impl FnMut(usize) -> Option<usize>,
) {
    let cfg = state.config();
    let (width, height) = (cfg.field.width, cfg.field.height);
    let top_speed = state.pursuer_limits().speed[1];
    let (pursuers, evaders) = (state.pursuers(), state.evaders());
    fly_toward(state, actions, |i| match target(i) {
        Some(j) => interception_point(&pursuers[i], top_speed, &evaders[j]),
        None => [width * 0.5, height * 0.5],
    });
}

/// Full speed toward `aim(i)` for every pursuer i, the scripted pursuers' steering: the aim
/// kept inside the field, and the heading turned back toward the centre near an edge. The
/// interceptors and the planner (`baselines/`) fly with it.
pub(crate) fn fly_toward(state: &StateView<'_>, actions: &mut [f32], mut aim: impl FnMut(usize) -> [f64; 2]) {
    let cfg = state.config();
    let dt = cfg.episode.dt;
    let (width, height) = (cfg.field.width, cfg.field.height);
    let limits = state.pursuer_limits();
    // Aim inside the field: an interception beyond the edge is a failure anyway. A field
    // narrower than two steps of flight has no such inside; aim at its centre line then
    // (clamp needs margin <= side - margin). The centre itself is never moved by it.
    let margin = (limits.speed[1] * dt).min(0.5 * width.min(height));
    for (i, p) in state.pursuers().iter().enumerate() {
        let point = aim(i);
        let point = [
            point[0].clamp(margin, width - margin),
            point[1].clamp(margin, height - margin),
        ];
        let mut desired = (point[1] - p.y).atan2(point[0] - p.x);
        if heading_out_soon(p, limits.a_alpha[1], dt, width, height) {
            desired = (height * 0.5 - p.y).atan2(width * 0.5 - p.x);
        }
        let a_alpha = wrap_angle(desired - p.heading) / dt;
        actions[ACTION_DIM * i] = 1.0;
        actions[ACTION_DIM * i + 1] = normalise(a_alpha, limits.a_alpha);
    }
}

/// Maps an acceleration inside `range` to the normalised [-1, 1] action.
fn normalise(value: f64, range: [f64; 2]) -> f32 {
    if range[1] <= range[0] {
        return 0.0;
    }
    ((2.0 * (value - range[0]) / (range[1] - range[0]) - 1.0).clamp(-1.0, 1.0)) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_inverts_scale() {
        let range = [-0.5, 0.5];
        assert_eq!(normalise(0.0, range), 0.0);
        assert_eq!(normalise(0.5, range), 1.0);
        assert_eq!(normalise(-3.0, range), -1.0);
    }
}
