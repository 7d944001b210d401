//! Which evader a pursuer goes for, by the two scripted rules: its allocated evader (then the
//! nearest), or the one about to leave the field first. The scripted interceptors fly them,
//! and the exit-aware reward shaping (`reward.shaping_target`) measures pursuers against
//! the second. Both read a [`StateView`], so they work on any environment.

use crate::geometry::{exit_time, interception_point, nearest_active};
use crate::state::StateView;

/// Pursuer `i`'s allocated evader while it is in the game, else the nearest active one;
/// None when no evader is active.
pub fn allocated_target(state: &StateView<'_>, i: usize) -> Option<usize> {
    let own = state.allocation().target[i];
    if state.evader_active()[own] {
        Some(own)
    } else {
        nearest_active(&state.pursuers()[i], state.evaders(), state.evader_active())
    }
}

/// The evader `ExitAwareInterceptor` chases with pursuer `i` in `state`: among
/// the active evaders it can reach inside the field before they would leave it flying
/// straight, the one that would leave first; else its allocated evader while that one is in
/// the game, else the nearest active one. None when no evader is active.
pub fn exit_aware_target(state: &StateView<'_>, i: usize) -> Option<usize> {
    let cfg = state.config();
    let (width, height) = (cfg.field.width, cfg.field.height);
    let top_speed = state.pursuer_limits().speed[1];
    let evaders = state.evaders();
    let active = state.evader_active();
    let p = &state.pursuers()[i];
    let field = |point: [f64; 2]| (0.0..=width).contains(&point[0]) && (0.0..=height).contains(&point[1]);
    // The time to the aim point (the interception point, or the evader itself when there is
    // none) at top speed, against the evader's own time to the edge.
    let reachable = evaders.iter().enumerate().filter_map(|(j, e)| {
        let aim = interception_point(p, top_speed, e);
        let t = (aim[0] - p.x).hypot(aim[1] - p.y) / top_speed;
        let exit = exit_time(e, width, height);
        (active[j] && t < exit && field(aim)).then_some((j, exit))
    });
    match reachable.min_by(|a, b| a.1.total_cmp(&b.1)) {
        Some((j, _)) => Some(j),
        None => allocated_target(state, i),
    }
}
