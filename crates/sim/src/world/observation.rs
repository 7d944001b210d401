//! Pursuer observations (docs/model.md §5, Fig. 10) and the centralised critic's global state, in two
//! selectable encodings of the same information (`[observation] encoding`).
//!
//! `paper` (the layout of Fig. 10, world frame), all scaled to about [-1, 1]:
//!
//! | slot | numbers | content |
//! |---|---|---|
//! | own | 5 | x / W, y / H, v / v_top, wrap(heading) / pi, team (0 or 1) |
//! | neighbours | 3 x 4 | the three nearest other pursuers within `comm_range`, nearest first: (dx / W, dy / H, dv / v_top, wrap(dheading) / pi) relative to pursuer i; zero when fewer are in range |
//! | evaders | m x 4 | its own evader first, then the others in index order: (dx / W, dy / H, v / v_top, wrap(heading) / pi), dx, dy relative to pursuer i; zero for a captured evader |
//!
//! `egocentric` (the default, docs/model.md §5; in pursuer i's own frame, x ahead, y to its left),
//! L = max(W, H):
//!
//! | slot | numbers | content |
//! |---|---|---|
//! | own | 8 | cos(heading), sin(heading), v / v_top, team, x / L, (W - x) / L, y / L, (H - y) / L (the four wall distances) |
//! | neighbours | 3 x 6 | present (1 or 0), range / L, cos and sin of the bearing relative to the heading, the neighbour's velocity in own frame / v_top (forward, left); all 0 when absent |
//! | evaders | m x 6 | the same six for every evader, own evader first; all 0 for a captured one |
//!
//! v_top is the larger of the two sides' top speeds. For 4-vs-2: 5 + 12 + 8 = 25 (paper) and
//! 8 + 18 + 12 = 38 (egocentric).
//!
//! Three wider encodings (the other UAVs' last turn rate and speed change; the bearing to
//! the interceptor's aim point; an evader's exit reach) were measured and did not learn
//! better, so they were removed (docs/experiments.md).
//!
//! This module owns the observation's size ([`observation_dim`],
//! [`ScenarioConfig::observation_dim`]).
//!
//! `observation.evader_slots = K` (any encoding) replaces the m evader slots with K: the
//! own evader, then the K - 1 nearest other active evaders, nearest first, zero-filled.
//!
//! `observation.evader_track = true` (any encoding) appends a track block: for every evader
//! slot, in the same order, its offset from the line it started on (left positive) over the
//! curve's k_c, capped at +-3, and the sine of its heading's turn from its first heading;
//! zero for an empty slot or a captured evader. Both are 0 for a straight evader, trace the
//! phase of the sinusoid for a curving one (eqs. 12-15), and leave the
//! sinusoid once an intelligent evader reacts: what the search's belief reads from the
//! track (`baselines/belief.rs`), in two numbers a network can use. 4-vs-2 egocentric with
//! the track: 38 + 4 = 42.

pub use crate::config::MAX_EVADER_SLOTS;
use crate::config::{ObservationEncoding, ScenarioConfig};
use crate::dynamics::{wrap_angle, UavState};
use crate::evader::EvaderPlan;
use crate::spatial::SpatialGrid;
use std::f64::consts::PI;

/// Other pursuers seen by each pursuer (docs/model.md §5).
pub const NEIGHBOURS: usize = 3;
/// Numbers per own-state block of the paper layout.
pub const OWN_FEATURES: usize = 5;
/// Numbers per neighbour or evader block of the paper layout.
pub const AGENT_FEATURES: usize = 4;
/// Numbers per own-state block of the egocentric encoding.
pub const EGO_OWN_FEATURES: usize = 8;
/// Numbers per neighbour or evader block of the egocentric encoding.
pub const EGO_AGENT_FEATURES: usize = 6;
/// Numbers per evader slot of the track block (`observation.evader_track`).
pub const TRACK_FEATURES: usize = 2;
/// Largest |offset| / k_c the track block writes: a curve stays within 2 (k_c (1 - cos(s /
/// k_c)) with the presets' m_c = k_c pi / 2), and an
/// intelligent evader that fled far from its line needs no finer number.
const TRACK_OFFSET_CAP: f64 = 3.0;

/// Evader slots in one pursuer's observation: `evader_slots` (`observation.evader_slots`)
/// when set, else one for each of the m evaders.
pub fn evader_slot_count(evader_slots: usize, m: usize) -> usize {
    match evader_slots {
        0 => m,
        k => k,
    }
}

/// Length of one pursuer's observation with `slots` evader slots (m, or
/// `observation.evader_slots` when that is set: [`ScenarioConfig::evader_slot_count`]),
/// without the track block ([`track_dim`]).
///
/// [`ScenarioConfig::evader_slot_count`]: crate::ScenarioConfig::evader_slot_count
pub fn observation_dim(encoding: ObservationEncoding, slots: usize) -> usize {
    let (own, agent) = block_sizes(encoding);
    own + NEIGHBOURS * agent + slots * agent
}

/// Length of the track block (`observation.evader_track`) with `slots` evader slots: 0 when
/// it is off.
pub fn track_dim(evader_track: bool, slots: usize) -> usize {
    if evader_track {
        slots * TRACK_FEATURES
    } else {
        0
    }
}

impl ScenarioConfig {
    /// Evader slots in one pursuer's observation: m, or `observation.evader_slots` when set.
    pub fn evader_slot_count(&self) -> usize {
        evader_slot_count(self.observation.evader_slots, self.evaders.count)
    }

    /// Length of one pursuer's observation (docs/model.md §5) under this config, the track
    /// block included when it is on.
    pub fn observation_dim(&self) -> usize {
        let slots = self.evader_slot_count();
        observation_dim(self.observation.encoding, slots) + track_dim(self.observation.evader_track, slots)
    }
}

/// Length of the global state without the track block: all n pursuers' observations,
/// concatenated in pursuer order.
pub fn global_state_dim(encoding: ObservationEncoding, n: usize, slots: usize) -> usize {
    n * observation_dim(encoding, slots)
}

fn block_sizes(encoding: ObservationEncoding) -> (usize, usize) {
    match encoding {
        ObservationEncoding::Paper => (OWN_FEATURES, AGENT_FEATURES),
        ObservationEncoding::Egocentric => (EGO_OWN_FEATURES, EGO_AGENT_FEATURES),
    }
}

/// Scales that map world units to observation units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct ObservationScale {
    /// Field width W.
    pub width: f64,
    /// Field height H.
    pub height: f64,
    /// Largest speed of either side.
    pub top_speed: f64,
    /// Communication range between pursuers.
    pub comm_range: f64,
    /// Which encoding to write.
    pub encoding: ObservationEncoding,
    /// 0: a slot for every evader; K: the own evader and the K - 1 nearest others.
    pub evader_slots: usize,
    /// Whether the track block follows the evader slots.
    pub evader_track: bool,
    /// The curve's k_c, the track offset's unit.
    pub curve_k: f64,
    /// `observation.length_scale`: the egocentric encoding's length unit, with ranges and
    /// wall distances capped at `LENGTH_CAP` of it; 0 for max(W, H), uncapped.
    pub length_scale: f64,
}

/// The cap on ranges and wall distances, in units of `observation.length_scale`, when that
/// is set: far is far, and a field larger than the one trained on reads like it.
pub const LENGTH_CAP: f64 = 2.0;

/// What an observation is built from.
pub(crate) struct ObservationInput<'a> {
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
    /// Whether each pursuer is still in the game: one out of it sees all zeros.
    pub pursuer_active: &'a [bool],
    /// Each pursuer's nearest others within the communication range, nearest first,
    /// `usize::MAX` for an empty slot (`env/neighbourhood.rs`).
    pub neighbours: &'a [[usize; NEIGHBOURS]],
    /// The active evaders binned for the nearest-evader slots (large teams; `None`: scan).
    pub evader_grid: Option<&'a SpatialGrid>,
    /// (sin, cos) of every UAV's heading, pursuers then evaders (see [`heading_directions`]).
    pub directions: &'a [(f64, f64)],
    /// Each evader's plan, read only for its origin (start and first heading), which the
    /// pursuers saw; the manoeuvre in it stays hidden.
    pub plans: &'a [EvaderPlan],
}

/// Fills `out` (n + m) with (sin, cos) of each pursuer's then each evader's heading: computed
/// once per step, where every observer would otherwise recompute them (n (1 + 3 + m) calls).
pub(crate) fn heading_directions(pursuers: &[UavState], evaders: &[UavState], out: &mut [(f64, f64)]) {
    for (d, u) in out.iter_mut().zip(pursuers.iter().chain(evaders)) {
        *d = u.heading.sin_cos();
    }
}

/// Writes pursuer `i`'s observation into `out` (length `observation_dim(encoding, slots)`,
/// plus `track_dim` when the track block is on).
pub(crate) fn write_observation(
    input: &ObservationInput<'_>,
    scale: &ObservationScale,
    i: usize,
    out: &mut [f32],
) {
    let slots = evader_slot_count(scale.evader_slots, input.evaders.len());
    let base = observation_dim(scale.encoding, slots);
    if !input.pursuer_active[i] {
        out[..base + track_dim(scale.evader_track, slots)].fill(0.0);
        return;
    }
    match scale.encoding {
        ObservationEncoding::Paper => write_paper(input, scale, i, &mut out[..base]),
        ObservationEncoding::Egocentric => write_egocentric(input, scale, i, &mut out[..base]),
    }
    if scale.evader_track {
        write_track(input, scale, i, &mut out[base..base + slots * TRACK_FEATURES]);
    }
}

/// The track block: offset from the first line over k_c and sine of the turn from the
/// first heading, per evader slot in the evader block's order. Out of line, so that the
/// path without it stays as tight as it was.
#[inline(never)]
fn write_track(input: &ObservationInput<'_>, scale: &ObservationScale, i: usize, out: &mut [f32]) {
    let order = EvaderOrder::of(input, scale, i);
    for (k, slot) in out.chunks_exact_mut(TRACK_FEATURES).enumerate() {
        let j = order.at(k);
        if j == usize::MAX || !input.evader_active[j] {
            slot.fill(0.0);
            continue;
        }
        let (e, plan) = (&input.evaders[j], &input.plans[j]);
        let (sin_b, cos_b) = plan.base_heading.sin_cos();
        let (dx, dy) = (e.x - plan.start[0], e.y - plan.start[1]);
        let offset = cos_b * dy - sin_b * dx;
        slot[0] = (offset / scale.curve_k).clamp(-TRACK_OFFSET_CAP, TRACK_OFFSET_CAP) as f32;
        slot[1] = (e.heading - plan.base_heading).sin() as f32;
    }
}

/// Which evader fills each evader slot of pursuer i's observation.
enum EvaderOrder {
    /// Every evader (docs/model.md §5): the own one first, then the others in index order.
    Every { own: usize },
    /// `observation.evader_slots = K`: see [`nearest_evader_order`].
    Nearest([usize; MAX_EVADER_SLOTS]),
}

impl EvaderOrder {
    #[inline(always)]
    fn of(input: &ObservationInput<'_>, scale: &ObservationScale, i: usize) -> Self {
        match scale.evader_slots {
            0 => EvaderOrder::Every { own: input.target[i] },
            k => EvaderOrder::Nearest(nearest_evader_order(input, i, k)),
        }
    }

    /// The evader in slot `k`, `usize::MAX` for an empty one.
    #[inline(always)]
    fn at(&self, k: usize) -> usize {
        match self {
            // Slot 0 is the own evader; slot k > 0 the (k - 1)-th of the others.
            EvaderOrder::Every { own } => match k {
                0 => *own,
                k if k - 1 < *own => k - 1,
                k => k,
            },
            EvaderOrder::Nearest(order) => order[k],
        }
    }
}

/// `observation.evader_slots = K`: pursuer i's own evader, then the K - 1 nearest other
/// active evaders, nearest first (equal distances in index order); `usize::MAX` marks an
/// empty slot. Kept sorted by insertion, like the neighbours. Out of line, so that the
/// every-evader path's code stays as tight as it was.
#[inline(never)]
fn nearest_evader_order(input: &ObservationInput<'_>, i: usize, k: usize) -> [usize; MAX_EVADER_SLOTS] {
    let me = &input.pursuers[i];
    let own = input.target[i];
    let mut order = [usize::MAX; MAX_EVADER_SLOTS];
    order[0] = own;
    if let Some(grid) = input.evader_grid {
        // The grid holds the active evaders only. Few slots (the swarm presets' one other
        // evader) take a small array: the search's cost is its slots' copies.
        let keep = |j: usize| j != own;
        if k <= 4 {
            let found = grid.nearest::<3>(me.x, me.y, f64::INFINITY, k - 1, keep);
            for (slot, &(j, _)) in order[1..k].iter_mut().zip(&found) {
                *slot = j;
            }
        } else {
            let found = grid.nearest::<MAX_EVADER_SLOTS>(me.x, me.y, f64::INFINITY, k - 1, keep);
            for (slot, &(j, _)) in order[1..k].iter_mut().zip(&found) {
                *slot = j;
            }
        }
        return order;
    }
    let mut dist = [f64::INFINITY; MAX_EVADER_SLOTS];
    // order[1..=others] holds the nearest so far, ascending; `filled` of them are set.
    let others = k - 1;
    let mut filled = 0;
    for (j, e) in input.evaders.iter().enumerate().filter(|_| others > 0) {
        if j == own || !input.evader_active[j] {
            continue;
        }
        let d = (e.x - me.x).powi(2) + (e.y - me.y).powi(2);
        if filled == others && d >= dist[others] {
            continue;
        }
        // The slot to fill: the next empty one, or the worst, which drops out.
        let mut at = if filled < others { filled + 1 } else { others };
        while at > 1 && d < dist[at - 1] {
            (order[at], dist[at]) = (order[at - 1], dist[at - 1]);
            at -= 1;
        }
        (order[at], dist[at]) = (j, d);
        filled = (filled + 1).min(others);
    }
    order
}

fn write_paper(input: &ObservationInput<'_>, scale: &ObservationScale, i: usize, out: &mut [f32]) {
    let me = &input.pursuers[i];
    let (inv_w, inv_h, inv_v) = (1.0 / scale.width, 1.0 / scale.height, 1.0 / scale.top_speed);
    out[0] = (me.x * inv_w) as f32;
    out[1] = (me.y * inv_h) as f32;
    out[2] = (me.v * inv_v) as f32;
    out[3] = (wrap_angle(me.heading) / PI) as f32;
    out[4] = if input.team[i] { 1.0 } else { 0.0 };

    let nearest = input.neighbours[i];
    let neighbours = &mut out[OWN_FEATURES..OWN_FEATURES + NEIGHBOURS * AGENT_FEATURES];
    for (slot, &j) in neighbours.chunks_exact_mut(AGENT_FEATURES).zip(nearest.iter()) {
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
    let order = EvaderOrder::of(input, scale, i);
    for (k, slot) in evader_block.chunks_exact_mut(AGENT_FEATURES).enumerate() {
        let j = order.at(k);
        if j == usize::MAX || !input.evader_active[j] {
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

/// The egocentric encoding: six numbers per neighbour or evader slot.
#[inline(always)]
fn write_egocentric(input: &ObservationInput<'_>, scale: &ObservationScale, i: usize, out: &mut [f32]) {
    let slot_width = EGO_AGENT_FEATURES;
    let me = &input.pursuers[i];
    let (inv_l, cap) = if scale.length_scale > 0.0 {
        (1.0 / scale.length_scale, LENGTH_CAP)
    } else {
        (1.0 / scale.width.max(scale.height), f64::INFINITY)
    };
    let inv_v = 1.0 / scale.top_speed;
    let n = input.pursuers.len();
    let (sin_h, cos_h) = input.directions[i];
    out[0] = cos_h as f32;
    out[1] = sin_h as f32;
    out[2] = (me.v * inv_v) as f32;
    out[3] = if input.team[i] { 1.0 } else { 0.0 };
    out[4] = (me.x * inv_l).min(cap) as f32;
    out[5] = ((scale.width - me.x) * inv_l).min(cap) as f32;
    out[6] = (me.y * inv_l).min(cap) as f32;
    out[7] = ((scale.height - me.y) * inv_l).min(cap) as f32;

    // Another UAV in pursuer i's frame: rotate world vectors by -heading.
    // Range and cos, sin of the bearing of the world point (x, y) in pursuer i's frame;
    // dead ahead for a point on top of it.
    let bearing = |x: f64, y: f64| {
        let (dx, dy) = (x - me.x, y - me.y);
        let range = (dx * dx + dy * dy).sqrt();
        let (fwd, left) = (cos_h * dx + sin_h * dy, -sin_h * dx + cos_h * dy);
        if range > 0.0 {
            (range, fwd / range, left / range)
        } else {
            (range, 1.0, 0.0)
        }
    };
    let relative = |other: &UavState, (so, co): (f64, f64), slot: &mut [f32]| {
        let (range, cos_b, sin_b) = bearing(other.x, other.y);
        let (vx, vy) = (other.v * co, other.v * so);
        slot[0] = 1.0;
        slot[1] = (range * inv_l).min(cap) as f32;
        slot[2] = cos_b as f32;
        slot[3] = sin_b as f32;
        slot[4] = ((cos_h * vx + sin_h * vy) * inv_v) as f32;
        slot[5] = ((-sin_h * vx + cos_h * vy) * inv_v) as f32;
    };

    let nearest = input.neighbours[i];
    let start = EGO_OWN_FEATURES;
    let neighbours = &mut out[start..start + NEIGHBOURS * slot_width];
    for (slot, &j) in neighbours.chunks_exact_mut(slot_width).zip(nearest.iter()) {
        if j == usize::MAX {
            slot.fill(0.0);
        } else {
            relative(&input.pursuers[j], input.directions[j], slot);
        }
    }
    let evader_block = &mut out[start + NEIGHBOURS * slot_width..];
    let order = EvaderOrder::of(input, scale, i);
    for (k, slot) in evader_block.chunks_exact_mut(slot_width).enumerate() {
        let j = order.at(k);
        if j != usize::MAX && input.evader_active[j] {
            relative(&input.evaders[j], input.directions[n + j], slot);
        } else {
            slot.fill(0.0);
        }
    }
}

/// Writes every pursuer's observation; the result is also the global state.
pub(crate) fn write_all_observations(
    input: &ObservationInput<'_>,
    scale: &ObservationScale,
    out: &mut [f32],
) {
    let slots = evader_slot_count(scale.evader_slots, input.evaders.len());
    let dim = observation_dim(scale.encoding, slots) + track_dim(scale.evader_track, slots);
    for (i, chunk) in out.chunks_exact_mut(dim).enumerate().take(input.pursuers.len()) {
        write_observation(input, scale, i, chunk);
    }
}

#[cfg(test)]
#[path = "observation_tests.rs"]
mod tests;
