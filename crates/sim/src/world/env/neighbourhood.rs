//! Who is near whom after a step: each pursuer's nearest neighbours (its observation), its
//! nearest other pursuer (the danger term), the pursuer pairs within the danger distance
//! (collisions), and the queries of captures and nearest evaders (docs/design.md, "Swarms").
//!
//! Small teams scan: an n x n table of squared distances. From `INDEXED_FROM` pursuers on,
//! uniform grids over the pursuers and the evaders answer the same queries in time that grows
//! with the agents near each one, not with n. Both routes give the same numbers, ties
//! included (`spatial.rs`; a test plays episodes both ways and compares them bit for bit).
//! Pursuers out of the game (swarm rules) are in neither.

use super::PursuitEnv;
use crate::dynamics::UavState;
use crate::observation::NEIGHBOURS;

/// Teams of at least this many pursuers use the grids. Below it the n x n scan is cheaper
/// (measured with `pursuit bench env`, docs/design.md).
pub(crate) const INDEXED_FROM: usize = 24;

/// No pursuer in a neighbour slot.
pub(crate) const EMPTY: usize = usize::MAX;

impl PursuitEnv {
    /// Recomputes the neighbour slots, the nearest-other distances and the close pairs (the
    /// previous step's kept in `close_before`) from the current positions and activity.
    pub(super) fn update_neighbourhood(&mut self) {
        std::mem::swap(&mut self.close_pairs, &mut self.close_before);
        self.close_pairs.clear();
        let range2 = self.config.sensing.comm_range.powi(2);
        // Within the range, inclusive: the smallest squared distance beyond it is the limit.
        let beyond = if range2.is_finite() {
            f64::from_bits(range2.to_bits() + 1)
        } else {
            f64::INFINITY
        };
        let danger2 = self.config.reward.danger_distance.powi(2);
        let n = self.n();
        if self.indexed {
            self.rebuild_pursuer_grid();
            let grid = &self.pursuer_grid;
            // The danger term is 0 from the safe distance on, so nearer than that is all it
            // needs: the nearest neighbour when the range covers it, else a query of its own.
            let near = self
                .config
                .reward
                .safe_distance
                .max(self.config.reward.danger_distance);
            let near2 = f64::from_bits(near.powi(2).to_bits() + 1);
            let range_covers_near = self.config.sensing.comm_range >= near;
            for i in 0..n {
                if !self.pursuer_active[i] {
                    self.neighbours[i] = [EMPTY; NEIGHBOURS];
                    self.nearest_other2[i] = f64::INFINITY;
                    continue;
                }
                let p = self.pursuers[i];
                let found = grid.nearest::<NEIGHBOURS>(p.x, p.y, beyond, NEIGHBOURS, |j| j != i);
                self.neighbours[i] = found.map(|(j, _)| j);
                self.nearest_other2[i] = if found[0].0 == EMPTY {
                    f64::INFINITY
                } else if range_covers_near || found[0].1 < near2 {
                    found[0].1
                } else {
                    grid.nearest::<1>(p.x, p.y, near2, 1, |j| j != i)[0].1
                };
                // No pair within the danger distance unless the nearest other is: then the
                // query (the range covers the danger distance, so the nearest is known).
                let maybe_close = !range_covers_near || self.nearest_other2[i] <= danger2;
                if maybe_close {
                    let close = &mut self.close_pairs;
                    grid.for_each_within(p.x, p.y, self.config.reward.danger_distance, |j, d2| {
                        if j > i && d2 <= danger2 {
                            close.push((i as u32, j as u32));
                        }
                    });
                }
            }
            // Each pursuer's pairs came in grid order.
            self.close_pairs.sort_unstable();
        } else {
            scan_distances2(&self.pursuers, &self.pursuer_active, &mut self.pursuer_distance2);
            let d2 = &self.pursuer_distance2;
            for a in 0..n {
                for b in a + 1..n {
                    if d2[a * n + b] <= danger2 {
                        self.close_pairs.push((a as u32, b as u32));
                    }
                }
            }
            // The danger term is 0 from the safe distance on: when that is within the range,
            // the nearest neighbour (or none) is all it needs.
            let near = self
                .config
                .reward
                .safe_distance
                .max(self.config.reward.danger_distance);
            let range_covers_near = self.config.sensing.comm_range >= near;
            for i in 0..n {
                let row = &self.pursuer_distance2[i * n..(i + 1) * n];
                let (slots, nearest2) = if self.pursuer_active[i] {
                    scan_neighbours(row, i, beyond)
                } else {
                    ([EMPTY; NEIGHBOURS], f64::INFINITY)
                };
                self.neighbours[i] = slots;
                self.nearest_other2[i] = if range_covers_near || !self.pursuer_active[i] {
                    nearest2
                } else {
                    row.iter()
                        .enumerate()
                        .filter(|&(k, _)| k != i)
                        .fold(f64::INFINITY, |a, (_, &d)| a.min(d))
                };
            }
        }
    }

    /// The grid over the active pursuers (indexed teams only).
    fn rebuild_pursuer_grid(&mut self) {
        let cell = self.pursuer_cell();
        let (pursuers, active) = (&self.pursuers, &self.pursuer_active);
        let points = (0..pursuers.len())
            .filter(|&i| active[i])
            .map(|i| (i, pursuers[i].x, pursuers[i].y));
        self.pursuer_grid.rebuild(cell, points);
    }

    /// The grid over the evaders still in the game, for the observations' nearest evaders
    /// (indexed teams only; the step rebuilds it once its captures and exits are known).
    pub(super) fn rebuild_evader_grid(&mut self) {
        if !self.indexed {
            return;
        }
        // About one active evader per cell, however many have left: the nearest is then
        // found in the first ring or two (a query has no range to stop it).
        let area = self.config.field.width * self.config.field.height;
        let left = self.evader_active.iter().filter(|&&a| a).count().max(1);
        let cell = (area / left as f64).sqrt().max(1.0);
        let (evaders, active) = (&self.evaders, &self.evader_active);
        let points = (0..evaders.len())
            .filter(|&j| active[j])
            .map(|j| (j, evaders[j].x, evaders[j].y));
        self.evader_grid.rebuild(cell, points);
    }

    /// The pursuer grid's cell side: the communication range, which makes the neighbour query
    /// a 3 x 3 block of cells, but no smaller than half the side that gives each pursuer a
    /// cell of the field (a short range would otherwise make cells nearly empty).
    fn pursuer_cell(&self) -> f64 {
        let area = self.config.field.width * self.config.field.height;
        let per_pursuer = (area / self.n() as f64).sqrt();
        self.config.sensing.comm_range.max(per_pursuer * 0.5).max(1.0)
    }

    /// Whether an active pursuer is within `radius` of `e` (the capture check).
    pub(super) fn pursuer_within(&self, e: &UavState, radius: f64) -> bool {
        let r2 = radius * radius;
        if self.indexed {
            self.pursuer_grid.any_within(e.x, e.y, radius)
        } else {
            self.pursuers
                .iter()
                .zip(&self.pursuer_active)
                .any(|(p, &a)| a && (p.x - e.x).powi(2) + (p.y - e.y).powi(2) <= r2)
        }
    }

    /// The active pursuers within `radius` of `e`, in index order, into `out` (what an
    /// intelligent evader reacts to); `found` is the grid path's reused index buffer. The scan path gives every active pursuer and leaves the
    /// radius test to the evader.
    pub(super) fn pursuers_near(
        &self,
        e: &UavState,
        radius: f64,
        found: &mut Vec<usize>,
        out: &mut Vec<UavState>,
    ) {
        out.clear();
        if self.indexed {
            found.clear();
            self.pursuer_grid
                .for_each_within(e.x, e.y, radius, |i, _| found.push(i));
            found.sort_unstable();
            out.extend(found.iter().map(|&i| self.pursuers[i]));
        } else {
            out.extend(
                self.pursuers
                    .iter()
                    .zip(&self.pursuer_active)
                    .filter(|(_, &a)| a)
                    .map(|(p, _)| *p),
            );
        }
    }

    /// Pursuer pairs within the danger distance now that were not at the last update.
    pub(super) fn new_close_pairs(&self) -> usize {
        let (mut before, mut count) = (self.close_before.iter().peekable(), 0);
        for pair in &self.close_pairs {
            while before.next_if(|b| *b < pair).is_some() {}
            if before.peek() != Some(&pair) {
                count += 1;
            }
        }
        count
    }
}

/// Fills `out` (n x n) with the squared distances between active pursuers; infinity for a
/// pair with one out of the game, 0 on the diagonal.
pub(crate) fn scan_distances2(pursuers: &[UavState], active: &[bool], out: &mut [f64]) {
    let n = pursuers.len();
    if active.iter().all(|&a| a) {
        // Everyone in the game (always, under the paper's rules): no test per pair.
        for a in 0..n {
            out[a * n + a] = 0.0;
            for b in a + 1..n {
                let (p, q) = (&pursuers[a], &pursuers[b]);
                let d2 = (p.x - q.x).powi(2) + (p.y - q.y).powi(2);
                out[a * n + b] = d2;
                out[b * n + a] = d2;
            }
        }
        return;
    }
    for a in 0..n {
        out[a * n + a] = 0.0;
        for b in a + 1..n {
            let (p, q) = (&pursuers[a], &pursuers[b]);
            let d2 = if active[a] && active[b] {
                (p.x - q.x).powi(2) + (p.y - q.y).powi(2)
            } else {
                f64::INFINITY
            };
            out[a * n + b] = d2;
            out[b * n + a] = d2;
        }
    }
}

/// The `NEIGHBOURS` nearest others of pursuer `i` with squared distance below `beyond`, from
/// its row of the distance table: nearest first, equal distances in index order, `EMPTY`
/// for a slot left; and the nearest one's squared distance (infinity when none). Kept sorted
/// by insertion into three named slots.
///
/// The empty slots start at `beyond`, so one comparison with the worst slot rejects both far
/// and out-of-range pursuers: the scan over a row is one predictable branch per pursuer (a
/// separate range test mispredicted about half the time).
#[inline(always)]
pub(crate) fn scan_neighbours(row: &[f64], i: usize, beyond: f64) -> ([usize; NEIGHBOURS], f64) {
    // Three named slots rather than an array: the worst distance stays in a register
    // instead of being reloaded from the stack after every store.
    const _: () = assert!(NEIGHBOURS == 3, "scan_neighbours keeps exactly three slots");
    let (mut d0, mut d1, mut d2) = (beyond, beyond, beyond);
    let (mut j0, mut j1, mut j2) = (EMPTY, EMPTY, EMPTY);
    let mut consider = |j: usize, d: f64| {
        if d >= d2 {
            return;
        }
        // Insert keeping d0 <= d1 <= d2; an equal distance goes after the ones already in.
        if d1 > d {
            (d2, j2) = (d1, j1);
            if d0 > d {
                (d1, j1) = (d0, j0);
                (d0, j0) = (d, j);
            } else {
                (d1, j1) = (d, j);
            }
        } else {
            (d2, j2) = (d, j);
        }
    };
    for (j, &d) in row[..i].iter().enumerate() {
        consider(j, d);
    }
    for (j, &d) in row[i + 1..].iter().enumerate() {
        consider(i + 1 + j, d);
    }
    ([j0, j1, j2], if j0 == EMPTY { f64::INFINITY } else { d0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::ScriptedInterceptor;
    use crate::config::{ExitRule, Reallocation, ScenarioConfig};
    use crate::policy::Policy;

    /// `env` with its queries forced through the grids (`on`) or the scans.
    fn routed(config: &ScenarioConfig, on: bool) -> PursuitEnv {
        let mut env = PursuitEnv::new(config.clone()).unwrap();
        env.indexed = on;
        let n = env.n();
        env.pursuer_distance2 = if on { Vec::new() } else { vec![0.0; n * n] };
        env
    }

    /// Plays episode `seed` both ways with the interceptor (plus a steady turn, so that
    /// pursuers cross and leave) and asserts every observation, reward, event and state equal.
    fn both_ways_agree(config: &ScenarioConfig, seed: u64) -> (usize, usize) {
        let (mut grid, mut scan) = (routed(config, true), routed(config, false));
        let (n, dim) = (grid.n(), grid.observation_dim());
        let (mut obs_g, mut obs_s) = (vec![0.0; n * dim], vec![0.0; n * dim]);
        grid.reset_into(seed, &mut obs_g).unwrap();
        scan.reset_into(seed, &mut obs_s).unwrap();
        assert_eq!(obs_g, obs_s, "reset observations");
        let mut policy = ScriptedInterceptor;
        let mut actions = vec![0.0; 2 * n];
        let (mut rewards_g, mut rewards_s) = (vec![0.0; n], vec![0.0; n]);
        let (mut collisions, mut steps) = (0, 0);
        while !grid.outcome().is_done() {
            policy.act(&grid.view(), &obs_g, &mut actions);
            for (i, a) in actions.chunks_mut(2).enumerate() {
                if i % 7 == 0 {
                    a[1] = 1.0;
                }
            }
            let o_g = grid.step_into(&actions, &mut obs_g, &mut rewards_g).unwrap();
            let o_s = scan.step_into(&actions, &mut obs_s, &mut rewards_s).unwrap();
            steps += 1;
            assert_eq!(o_g, o_s, "step {steps}");
            assert_eq!(obs_g, obs_s, "observations at step {steps}");
            assert_eq!(rewards_g, rewards_s, "rewards at step {steps}");
            assert_eq!(grid.reward_terms(), scan.reward_terms(), "terms at step {steps}");
            assert_eq!(
                grid.captured_now(),
                scan.captured_now(),
                "captures at step {steps}"
            );
            assert_eq!(
                grid.out_of_bounds_now(),
                scan.out_of_bounds_now(),
                "exits at step {steps}"
            );
            assert_eq!(
                grid.collisions_now(),
                scan.collisions_now(),
                "collisions at step {steps}"
            );
            assert_eq!(grid.evaders(), scan.evaders(), "evaders at step {steps}");
            assert_eq!(grid.allocation(), scan.allocation(), "allocation at step {steps}");
            collisions += grid.collisions_now();
        }
        (steps, collisions)
    }

    fn swarm(n: usize, m: usize, side: f64) -> ScenarioConfig {
        let mut config = ScenarioConfig::paper(n, m);
        config.field.width = side;
        config.field.height = side;
        config.observation.evader_slots = 3;
        config.episode.exit_rule = ExitRule::Swarm;
        config.allocation.reallocation = Reallocation::Local;
        // A wide danger zone, so that collisions happen and are compared.
        config.reward.danger_distance = 20.0;
        config.reward.safe_distance = 40.0;
        config
    }

    #[test]
    fn grids_and_scans_play_the_same_episodes() {
        let mut steps = 0;
        let mut collisions = 0;
        for (k, config) in [
            swarm(64, 32, 2000.0),
            swarm(40, 12, 700.0),
            ScenarioConfig::paper(8, 3),
        ]
        .iter()
        .enumerate()
        {
            for seed in 0..3 {
                let (s, c) = both_ways_agree(config, 100 * k as u64 + seed);
                steps += s;
                collisions += c;
            }
        }
        // The comparison covered long episodes and pairs coming close.
        assert!(
            steps > 300 && collisions > 0,
            "{steps} steps, {collisions} collisions"
        );
    }
}
