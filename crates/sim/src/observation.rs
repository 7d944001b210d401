//! Pursuer observations (SPEC 5, Fig. 10) and the centralised critic's global state.
//!
//! Layout of pursuer i's observation, all scaled to about [-1, 1]:
//!
//! | slot | numbers | content |
//! |---|---|---|
//! | own | 5 | x / W, y / H, v / v_top, wrap(heading) / pi, team (0 or 1) |
//! | neighbours | 3 x 4 | the three nearest other pursuers within `comm_range`, nearest first: (dx / W, dy / H, dv / v_top, wrap(dheading) / pi) relative to pursuer i; zero when fewer are in range |
//! | evaders | m x 4 | its own evader first, then the others in index order: (dx / W, dy / H, v / v_top, wrap(heading) / pi), dx, dy relative to pursuer i; zero for a captured evader |
//!
//! v_top is the larger of the two sides' top speeds. For 4-vs-2 this is 5 + 12 + 8 = 25.

use crate::dynamics::{wrap_angle, UavState};
use std::f64::consts::PI;

/// Other pursuers seen by each pursuer (SPEC 5).
pub const NEIGHBOURS: usize = 3;
/// Numbers per own-state block.
pub const OWN_FEATURES: usize = 5;
/// Numbers per neighbour or evader block.
pub const AGENT_FEATURES: usize = 4;

/// Length of one pursuer's observation with m evaders.
pub fn observation_dim(m: usize) -> usize {
    OWN_FEATURES + NEIGHBOURS * AGENT_FEATURES + m * AGENT_FEATURES
}

/// Length of the global state: all n pursuers' observations, concatenated in pursuer order.
pub fn global_state_dim(n: usize, m: usize) -> usize {
    n * observation_dim(m)
}

/// Scales that map world units to observation units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservationScale {
    /// Field width W.
    pub width: f64,
    /// Field height H.
    pub height: f64,
    /// Largest speed of either side.
    pub top_speed: f64,
    /// Communication range between pursuers.
    pub comm_range: f64,
}

/// What an observation is built from.
pub struct ObservationInput<'a> {
    /// All pursuers.
    pub pursuers: &'a [UavState],
    /// All evaders.
    pub evaders: &'a [UavState],
    /// Whether each evader is still in the game.
    pub evader_active: &'a [bool],
    /// Each pursuer's evader.
    pub target: &'a [usize],
    /// Each pursuer's team flag.
    pub team: &'a [bool],
    /// Squared distances between pursuers, n x n row-major (see [`pursuer_distances2`]).
    pub pursuer_distance2: &'a [f64],
}

/// Fills `out` (n x n) with the squared distances between all pursuers, computed once per
/// step and shared by observations, the danger term and collision counting.
pub fn pursuer_distances2(pursuers: &[UavState], out: &mut [f64]) {
    let n = pursuers.len();
    for a in 0..n {
        out[a * n + a] = 0.0;
        for b in a + 1..n {
            let (p, q) = (&pursuers[a], &pursuers[b]);
            let d2 = (p.x - q.x).powi(2) + (p.y - q.y).powi(2);
            out[a * n + b] = d2;
            out[b * n + a] = d2;
        }
    }
}

/// Writes pursuer `i`'s observation into `out` (length `observation_dim(m)`).
pub fn write_observation(input: &ObservationInput<'_>, scale: &ObservationScale, i: usize, out: &mut [f32]) {
    let me = &input.pursuers[i];
    let (inv_w, inv_h, inv_v) = (1.0 / scale.width, 1.0 / scale.height, 1.0 / scale.top_speed);
    out[0] = (me.x * inv_w) as f32;
    out[1] = (me.y * inv_h) as f32;
    out[2] = (me.v * inv_v) as f32;
    out[3] = (wrap_angle(me.heading) / PI) as f32;
    out[4] = if input.team[i] { 1.0 } else { 0.0 };

    // The nearest NEIGHBOURS pursuers in range, kept sorted by an insertion into a tiny array.
    let range2 = scale.comm_range * scale.comm_range;
    let mut nearest: [(f64, usize); NEIGHBOURS] = [(f64::INFINITY, usize::MAX); NEIGHBOURS];
    let n = input.pursuers.len();
    for (j, &d2) in input.pursuer_distance2[i * n..(i + 1) * n].iter().enumerate() {
        if j == i {
            continue;
        }
        if d2 > range2 || d2 >= nearest[NEIGHBOURS - 1].0 {
            continue;
        }
        let mut k = NEIGHBOURS - 1;
        while k > 0 && nearest[k - 1].0 > d2 {
            nearest[k] = nearest[k - 1];
            k -= 1;
        }
        nearest[k] = (d2, j);
    }
    let neighbours = &mut out[OWN_FEATURES..OWN_FEATURES + NEIGHBOURS * AGENT_FEATURES];
    for (slot, &(_, j)) in neighbours.chunks_exact_mut(AGENT_FEATURES).zip(nearest.iter()) {
        if j == usize::MAX {
            slot.fill(0.0);
            continue;
        }
        let other = &input.pursuers[j];
        slot[0] = ((other.x - me.x) * inv_w) as f32;
        slot[1] = ((other.y - me.y) * inv_h) as f32;
        slot[2] = ((other.v - me.v) * inv_v) as f32;
        slot[3] = (wrap_angle(other.heading - me.heading) / PI) as f32;
    }

    let evader_block = &mut out[OWN_FEATURES + NEIGHBOURS * AGENT_FEATURES..];
    let own_target = input.target[i];
    let order = std::iter::once(own_target).chain((0..input.evaders.len()).filter(|&j| j != own_target));
    for (slot, j) in evader_block.chunks_exact_mut(AGENT_FEATURES).zip(order) {
        if !input.evader_active[j] {
            slot.fill(0.0);
            continue;
        }
        let e = &input.evaders[j];
        slot[0] = ((e.x - me.x) * inv_w) as f32;
        slot[1] = ((e.y - me.y) * inv_h) as f32;
        slot[2] = (e.v * inv_v) as f32;
        slot[3] = (wrap_angle(e.heading) / PI) as f32;
    }
}

/// Writes every pursuer's observation; the result is also the global state.
pub fn write_all_observations(input: &ObservationInput<'_>, scale: &ObservationScale, out: &mut [f32]) {
    let dim = observation_dim(input.evaders.len());
    for (i, chunk) in out.chunks_exact_mut(dim).enumerate().take(input.pursuers.len()) {
        write_observation(input, scale, i, chunk);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
    }

    #[test]
    fn layout_of_4v2_observation_by_hand() {
        let pursuers = [
            s(100.0, 100.0, 2.0, 0.5),
            s(150.0, 100.0, 1.0, 0.0),
            s(100.0, 400.0, 2.5, 3.0),
            s(110.0, 100.0, 1.5, -0.5),
        ];
        let evaders = [s(300.0, 200.0, 4.0, 1.0), s(50.0, 50.0, 5.0, -1.0)];
        let active = [true, true];
        let target = [1, 0, 0, 1];
        let team = [true, true, true, true];
        let mut d2 = vec![0.0; 16];
        pursuer_distances2(&pursuers, &mut d2);
        let input = ObservationInput {
            pursuers: &pursuers,
            evaders: &evaders,
            evader_active: &active,
            target: &target,
            team: &team,
            pursuer_distance2: &d2,
        };
        let scale = ObservationScale {
            width: 500.0,
            height: 500.0,
            top_speed: 5.0,
            comm_range: 200.0,
        };
        assert_eq!(observation_dim(2), 25);
        let mut out = [9.0f32; 25];
        write_observation(&input, &scale, 0, &mut out);
        let expect: [f32; 25] = [
            0.2,
            0.2,
            0.4,
            (0.5 / PI) as f32,
            1.0,
            // nearest: p3 at 10 m, then p1 at 50 m; p2 (300 m) is out of range -> zeros
            0.02,
            0.0,
            -0.1,
            (-1.0 / PI) as f32,
            0.1,
            0.0,
            -0.2,
            (-0.5 / PI) as f32,
            0.0,
            0.0,
            0.0,
            0.0,
            // own evader e1 first, then e0
            -0.1,
            -0.1,
            1.0,
            (-1.0 / PI) as f32,
            0.4,
            0.2,
            0.8,
            (1.0 / PI) as f32,
        ];
        for (k, (a, b)) in out.iter().zip(expect.iter()).enumerate() {
            assert!((a - b).abs() < 1e-6, "slot {k}: {a} vs {b}");
        }
    }

    #[test]
    fn captured_evader_and_missing_neighbours_are_zero() {
        let pursuers = [s(10.0, 10.0, 1.0, 0.0), s(400.0, 400.0, 1.0, 0.0)];
        let evaders = [s(20.0, 20.0, 3.0, 0.0), s(30.0, 30.0, 3.0, 0.0)];
        let active = [false, true];
        let mut d2 = vec![0.0; 4];
        pursuer_distances2(&pursuers, &mut d2);
        let input = ObservationInput {
            pursuers: &pursuers,
            evaders: &evaders,
            evader_active: &active,
            target: &[0, 1],
            team: &[false, false],
            pursuer_distance2: &d2,
        };
        let scale = ObservationScale {
            width: 500.0,
            height: 500.0,
            top_speed: 5.0,
            comm_range: 100.0,
        };
        let mut out = vec![7.0f32; observation_dim(2)];
        write_observation(&input, &scale, 0, &mut out);
        assert!(out[5..17].iter().all(|&x| x == 0.0));
        assert!(out[17..21].iter().all(|&x| x == 0.0));
        assert!(out[21..25].iter().any(|&x| x != 0.0));
        assert_eq!(out[4], 0.0);
    }
}
