//! Task allocation (docs/model.md §3, eqs. 4-8): Apollonius circles, the advantage matrix and the exact
//! optimal assignment under "each pursuer one evader, each evader at least one", at reset
//! over every evader and, after a capture, over the evaders still in the game.

use crate::config::AllocationRule;

/// The Apollonius circle of a pursuer P and an evader E (eq. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApolloniusCircle {
    /// Speed ratio k = v_E / v_P.
    pub k: f64,
    /// Centre C = (E - k^2 P) / (1 - k^2).
    pub centre: [f64; 2],
    /// Radius R = k |E - P| / |1 - k^2|.
    pub radius: f64,
}

/// Smallest |1 - k^2| (and pursuer speed) used, so that k = 1 or a standing pursuer gives a
/// huge but finite circle instead of a division by zero (docs/model.md §8).
const MIN_DENOMINATOR: f64 = 1e-9;

/// The Apollonius circle for pursuer position `p` with speed `v_p` and evader `e` with `v_e`.
/// Works for k < 1 and k > 1 (docs/model.md §8: |1 - k^2| in the radius).
pub fn apollonius_circle(p: [f64; 2], v_p: f64, e: [f64; 2], v_e: f64) -> ApolloniusCircle {
    let k = v_e / v_p.max(MIN_DENOMINATOR);
    let mut denom = 1.0 - k * k;
    if denom.abs() < MIN_DENOMINATOR {
        denom = if denom < 0.0 {
            -MIN_DENOMINATOR
        } else {
            MIN_DENOMINATOR
        };
    }
    let k2 = k * k;
    let centre = [(e[0] - k2 * p[0]) / denom, (e[1] - k2 * p[1]) / denom];
    let dist = ((e[0] - p[0]).powi(2) + (e[1] - p[1]).powi(2)).sqrt();
    ApolloniusCircle {
        k,
        centre,
        radius: k * dist / denom.abs(),
    }
}

/// The advantage X_ij of a pursuer at `p` over its Apollonius circle `c`.
pub fn advantage(rule: AllocationRule, p: [f64; 2], c: &ApolloniusCircle) -> f64 {
    match rule {
        // eq. 4: X = C_x - R, the left-most x of the circle.
        AllocationRule::PaperEq4 => c.centre[0] - c.radius,
        // Rotation-invariant variant (docs/model.md §8): minus the distance from the pursuer to the
        // farthest point of the circle, i.e. the worst case it must fly to meet the evader.
        AllocationRule::RotationInvariant => {
            let d = ((c.centre[0] - p[0]).powi(2) + (c.centre[1] - p[1]).powi(2)).sqrt();
            -(d + c.radius)
        }
    }
}

/// The outcome of the allocation: advantage matrix, each pursuer's evader, team flags.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Allocation {
    /// Number of pursuers n.
    pub n: usize,
    /// Number of evaders m.
    pub m: usize,
    /// X_ij row-major, n rows of m.
    pub advantage: Vec<f64>,
    /// target[i] = the evader assigned to pursuer i.
    pub target: Vec<usize>,
    /// team[i]: two or more pursuers share pursuer i's evader.
    pub team: Vec<bool>,
}

impl Allocation {
    /// X_ij.
    pub fn advantage_of(&self, pursuer: usize, evader: usize) -> f64 {
        self.advantage[pursuer * self.m + evader]
    }

    /// The pursuers assigned to `evader`.
    pub fn pursuers_of(&self, evader: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.n).filter(move |&i| self.target[i] == evader)
    }

    /// sum_i X_{i, target(i)}, the objective of eq. 7.
    pub fn total_advantage(&self) -> f64 {
        (0..self.n).map(|i| self.advantage_of(i, self.target[i])).sum()
    }
}

/// Builds the advantage matrix from positions and speeds, then assigns optimally.
pub fn allocate(
    rule: AllocationRule,
    pursuers: &[([f64; 2], f64)],
    evaders: &[([f64; 2], f64)],
) -> Allocation {
    let (n, m) = (pursuers.len(), evaders.len());
    let advantage = advantage_matrix(rule, pursuers, evaders);
    let target = optimal_assignment(&advantage, n, m);
    let team = team_flags(&target, m);
    Allocation {
        n,
        m,
        advantage,
        target,
        team,
    }
}

/// X_ij for every pursuer (rows) and evader (columns), row-major. Written into a sized
/// matrix rather than pushed, so that the inner loop over evaders has no capacity checks and
/// can be vectorised; the arithmetic is `apollonius_circle` and `advantage`'s, bit for bit.
fn advantage_matrix(
    rule: AllocationRule,
    pursuers: &[([f64; 2], f64)],
    evaders: &[([f64; 2], f64)],
) -> Vec<f64> {
    let m = evaders.len();
    let mut advantage = vec![0.0; pursuers.len() * m];
    for (row, &(p, v_p)) in advantage.chunks_exact_mut(m.max(1)).zip(pursuers) {
        for (x, &(e, v_e)) in row.iter_mut().zip(evaders) {
            *x = self::advantage(rule, p, &apollonius_circle(p, v_p, e, v_e));
        }
    }
    advantage
}

/// The allocation among the evaders with `active[j]` set only (docs/model.md §3: re-run after a
/// capture). The advantage matrix still covers every evader, so indices keep their meaning;
/// captured evaders get no pursuer. Needs at least one active evader and n >= active count.
pub fn allocate_among_active(
    rule: AllocationRule,
    pursuers: &[([f64; 2], f64)],
    evaders: &[([f64; 2], f64)],
    active: &[bool],
) -> Allocation {
    // Every pursuer in the game: each gets a target, so no earlier one is kept.
    let n = pursuers.len();
    allocate_among(rule, pursuers, evaders, &vec![true; n], active, &vec![0; n])
}

/// The allocation among the active pursuers and evaders only (swarm rules, docs/model.md §3):
/// `allocate_among_active` over the pursuers still in the game, who keep "each evader at least
/// one pursuer" while they outnumber the evaders; with fewer pursuers than evaders each takes
/// a distinct evader (the best such matching). A pursuer out of the game keeps its entry of
/// `previous` and counts in no team. Needs an active pursuer and an active evader.
pub fn allocate_among(
    rule: AllocationRule,
    pursuers: &[([f64; 2], f64)],
    evaders: &[([f64; 2], f64)],
    pursuer_active: &[bool],
    evader_active: &[bool],
    previous: &[usize],
) -> Allocation {
    let (n, m) = (pursuers.len(), evaders.len());
    let rows: Vec<usize> = (0..n).filter(|&i| pursuer_active[i]).collect();
    let columns: Vec<usize> = (0..m).filter(|&j| evader_active[j]).collect();
    let advantage = advantage_matrix(rule, pursuers, evaders);
    let (r, k) = (rows.len(), columns.len());
    let sub: Vec<f64> = rows
        .iter()
        .flat_map(|&i| columns.iter().map(move |&j| (i, j)))
        .map(|(i, j)| advantage[i * m + j])
        .collect();
    let chosen: Vec<usize> = if r >= k {
        optimal_assignment(&sub, r, k)
    } else {
        // Fewer pursuers than evaders: the matching of largest total advantage.
        let cost: Vec<f64> = sub.iter().map(|x| -x).collect();
        hungarian_min(&cost, r, k)
    };
    let mut target = previous.to_vec();
    for (&i, c) in rows.iter().zip(chosen) {
        target[i] = columns[c];
    }
    let team = active_team_flags(&target, pursuer_active, m);
    Allocation {
        n,
        m,
        advantage,
        target,
        team,
    }
}

/// The local reallocation (`allocation.reallocation = "local"`, docs/model.md §3): every active
/// pursuer whose evader left the game takes its best active evader (the largest X_ij, the
/// first on a tie); then each active evader left without an active pursuer (a pursuer's exit)
/// takes, of the pursuers whose evader keeps another, the one with the largest X_ij. Everyone
/// else keeps its evader, so the cost grows with the pursuers moved times m, not with the
/// n x m assignment. The advantage rows of the pursuers examined are brought up to date; the
/// others stay as they were last computed.
pub fn reallocate_local(
    rule: AllocationRule,
    pursuers: &[([f64; 2], f64)],
    evaders: &[([f64; 2], f64)],
    pursuer_active: &[bool],
    evader_active: &[bool],
    alloc: &mut Allocation,
) {
    let (n, m) = (pursuers.len(), evaders.len());
    let x = |i: usize, j: usize| {
        let (p, v_p) = pursuers[i];
        let (e, v_e) = evaders[j];
        advantage(rule, p, &apollonius_circle(p, v_p, e, v_e))
    };
    for i in 0..n {
        if !pursuer_active[i] || evader_active[alloc.target[i]] {
            continue;
        }
        let mut best: Option<(usize, f64)> = None;
        for j in (0..m).filter(|&j| evader_active[j]) {
            let v = x(i, j);
            alloc.advantage[i * m + j] = v;
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((j, v));
            }
        }
        if let Some((j, _)) = best {
            alloc.target[i] = j;
        }
    }
    let mut count = vec![0usize; m];
    for i in (0..n).filter(|&i| pursuer_active[i]) {
        count[alloc.target[i]] += 1;
    }
    for j in 0..m {
        if !evader_active[j] || count[j] > 0 {
            continue;
        }
        let mut best: Option<(usize, f64)> = None;
        for i in (0..n).filter(|&i| pursuer_active[i] && count[alloc.target[i]] >= 2) {
            let v = x(i, j);
            alloc.advantage[i * m + j] = v;
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((i, v));
            }
        }
        if let Some((i, _)) = best {
            count[alloc.target[i]] -= 1;
            alloc.target[i] = j;
            count[j] += 1;
        }
    }
    alloc.team = active_team_flags(&alloc.target, pursuer_active, m);
}

/// `team_flags` over the active pursuers only; an inactive pursuer is in no team.
fn active_team_flags(target: &[usize], active: &[bool], m: usize) -> Vec<bool> {
    let mut count = vec![0usize; m];
    for (&j, _) in target.iter().zip(active).filter(|(_, &a)| a) {
        count[j] += 1;
    }
    target
        .iter()
        .zip(active)
        .map(|(&j, &a)| a && count[j] >= 2)
        .collect()
}

/// team[i] is true when two or more pursuers share pursuer i's evader.
pub fn team_flags(target: &[usize], m: usize) -> Vec<bool> {
    let mut count = vec![0usize; m];
    for &j in target {
        count[j] += 1;
    }
    target.iter().map(|&j| count[j] >= 2).collect()
}

/// The assignment maximising sum X_ij (eqs. 7-8) with each pursuer taking exactly one evader
/// and each evader at least one pursuer; requires n >= m >= 1.
///
/// Reduction to a rectangular assignment (Hungarian, O(m^2 n)): every pursuer first takes
/// its best evader (value best_i); then each evader picks one distinct pursuer to cover it,
/// paying best_i - X_ij for moving that pursuer off its best. Any feasible assignment is such
/// a cover plus best choices for the rest, so the cheapest cover is the optimum. (The square
/// n x n reduction, with n - m copies of a "free" column, costs O(n^3): at 64v32 the
/// allocation was 75 % of an env step.)
pub fn optimal_assignment(advantage: &[f64], n: usize, m: usize) -> Vec<usize> {
    assert!(
        n >= m && m >= 1,
        "optimal_assignment needs n >= m >= 1 (n = {n}, m = {m})"
    );
    assert_eq!(advantage.len(), n * m, "advantage must have n * m entries");
    let row = |i: usize| &advantage[i * m..(i + 1) * m];
    let best: Vec<usize> = (0..n)
        .map(|i| {
            let r = row(i);
            (0..m).fold(0, |b, j| if r[j] > r[b] { j } else { b })
        })
        .collect();
    // Rows are evaders, columns pursuers.
    let mut cost = vec![0.0; m * n];
    for j in 0..m {
        for i in 0..n {
            cost[j * n + i] = row(i)[best[i]] - row(i)[j];
        }
    }
    let mut target = best;
    for (j, i) in hungarian_min(&cost, m, n).into_iter().enumerate() {
        target[i] = j;
    }
    target
}

/// Minimum-cost matching of every row of a `rows x cols` row-major cost matrix
/// (rows <= cols) to distinct columns; returns the column of each row. Shortest augmenting
/// paths with row and column potentials.
fn hungarian_min(cost: &[f64], rows: usize, cols: usize) -> Vec<usize> {
    // 1-based arrays; index 0 is the virtual column/row of the augmenting search.
    let mut u = vec![0.0f64; rows + 1];
    let mut v = vec![0.0f64; cols + 1];
    let mut row_of_col = vec![0usize; cols + 1];
    let mut way = vec![0usize; cols + 1];
    let mut min_slack = vec![0.0f64; cols + 1];
    let mut used = vec![false; cols + 1];
    for i in 1..=rows {
        row_of_col[0] = i;
        let mut col = 0usize;
        min_slack.fill(f64::INFINITY);
        used.fill(false);
        loop {
            used[col] = true;
            let row = row_of_col[col];
            let mut delta = f64::INFINITY;
            let mut next_col = 0usize;
            for j in 1..=cols {
                if used[j] {
                    continue;
                }
                let slack = cost[(row - 1) * cols + (j - 1)] - u[row] - v[j];
                if slack < min_slack[j] {
                    min_slack[j] = slack;
                    way[j] = col;
                }
                if min_slack[j] < delta {
                    delta = min_slack[j];
                    next_col = j;
                }
            }
            for j in 0..=cols {
                if used[j] {
                    u[row_of_col[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_slack[j] -= delta;
                }
            }
            col = next_col;
            if row_of_col[col] == 0 {
                break;
            }
        }
        // Flip the augmenting path back to the virtual column.
        loop {
            let prev = way[col];
            row_of_col[col] = row_of_col[prev];
            col = prev;
            if col == 0 {
                break;
            }
        }
    }
    let mut col_of_row = vec![0usize; rows];
    for j in 1..=cols {
        if row_of_col[j] != 0 {
            col_of_row[row_of_col[j] - 1] = j - 1;
        }
    }
    col_of_row
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Best objective over every assignment that gives each evader at least one pursuer.
    fn brute_force(adv: &[f64], n: usize, m: usize) -> f64 {
        let mut best = f64::NEG_INFINITY;
        let mut choice = vec![0usize; n];
        loop {
            let mut covered = vec![false; m];
            for &j in &choice {
                covered[j] = true;
            }
            if covered.iter().all(|&c| c) {
                let value: f64 = (0..n).map(|i| adv[i * m + choice[i]]).sum();
                best = best.max(value);
            }
            // next choice in base m
            let mut i = 0;
            loop {
                if i == n {
                    return best;
                }
                choice[i] += 1;
                if choice[i] < m {
                    break;
                }
                choice[i] = 0;
                i += 1;
            }
        }
    }

    fn feasible(target: &[usize], m: usize) -> bool {
        (0..m).all(|j| target.contains(&j))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn assignment_matches_brute_force(
            (n, m, adv) in (1usize..=7).prop_flat_map(|n| (Just(n), 1usize..=n))
                .prop_flat_map(|(n, m)| (Just(n), Just(m), proptest::collection::vec(-500.0f64..500.0, n * m)))
        ) {
            let target = optimal_assignment(&adv, n, m);
            prop_assert!(feasible(&target, m), "infeasible {target:?}");
            let value: f64 = (0..n).map(|i| adv[i * m + target[i]]).sum();
            let best = brute_force(&adv, n, m);
            prop_assert!((value - best).abs() < 1e-6 * (1.0 + best.abs()), "got {value}, brute force {best}");
        }
    }

    #[test]
    fn k_equal_one_and_standing_pursuer_stay_finite() {
        let c = apollonius_circle([0.0, 0.0], 2.0, [10.0, 0.0], 2.0);
        assert!(c.centre[0].is_finite() && c.radius.is_finite());
        let c = apollonius_circle([0.0, 0.0], 0.0, [10.0, 0.0], 2.0);
        assert!(c.centre[0].is_finite() && c.radius.is_finite());
    }

    #[test]
    fn slower_evader_circle_contains_evader_and_excludes_pursuer() {
        // k = 0.5: C = (E - P/4) / (3/4), R = 0.5 |E - P| / 0.75.
        let c = apollonius_circle([0.0, 0.0], 2.0, [30.0, 0.0], 1.0);
        assert!((c.centre[0] - 40.0).abs() < 1e-12 && c.centre[1].abs() < 1e-12);
        assert!((c.radius - 20.0).abs() < 1e-12);
        assert!((advantage(AllocationRule::PaperEq4, [0.0, 0.0], &c) - 20.0).abs() < 1e-12);
        assert!((advantage(AllocationRule::RotationInvariant, [0.0, 0.0], &c) + 60.0).abs() < 1e-12);
    }

    #[test]
    fn rotation_invariant_rule_ignores_rotation_but_eq4_does_not() {
        let rotate = |p: [f64; 2], a: f64| [p[0] * a.cos() - p[1] * a.sin(), p[0] * a.sin() + p[1] * a.cos()];
        let (p, e) = ([12.0, -40.0], [130.0, 75.0]);
        let c0 = apollonius_circle(p, 2.3, e, 1.1);
        let c1 = apollonius_circle(rotate(p, 1.0), 2.3, rotate(e, 1.0), 1.1);
        let inv0 = advantage(AllocationRule::RotationInvariant, p, &c0);
        let inv1 = advantage(AllocationRule::RotationInvariant, rotate(p, 1.0), &c1);
        assert!((inv0 - inv1).abs() < 1e-9);
        let eq4_0 = advantage(AllocationRule::PaperEq4, p, &c0);
        let eq4_1 = advantage(AllocationRule::PaperEq4, rotate(p, 1.0), &c1);
        assert!((eq4_0 - eq4_1).abs() > 1.0);
    }

    /// The local reallocation after pursuer 1, evader 1's only pursuer, left the game; the
    /// others start on evaders `targets` (pursuer 2 is the nearest to evader 1, pursuer 0 the
    /// next).
    fn after_an_exit(targets: [usize; 3]) -> Vec<usize> {
        let pursuers = [([0.0, 0.0], 30.0), ([500.0, 500.0], 30.0), ([60.0, 0.0], 30.0)];
        let evaders = [([-300.0, 0.0], 20.0), ([120.0, 0.0], 20.0), ([0.0, 400.0], 20.0)];
        let mut alloc = Allocation {
            n: 3,
            m: 3,
            advantage: vec![0.0; 9],
            target: targets.to_vec(),
            team: vec![false; 3],
        };
        let rule = AllocationRule::RotationInvariant;
        let active = [true, false, true];
        reallocate_local(
            rule,
            &pursuers,
            &evaders,
            &active,
            &[true, true, true],
            &mut alloc,
        );
        alloc.target
    }

    #[test]
    fn an_uncovered_evader_takes_only_a_pursuer_whose_evader_keeps_another() {
        // Pursuers 0 and 2 share evader 0: the one nearer to evader 1 moves there.
        assert_eq!(after_an_exit([0, 1, 0]), vec![0, 1, 1]);
        // Each on an evader of its own: moving either would uncover its evader, so evader 1
        // stays without a pursuer.
        assert_eq!(after_an_exit([0, 1, 2]), vec![0, 1, 2]);
        assert_eq!(after_an_exit([2, 1, 0]), vec![2, 1, 0]);
    }

    #[test]
    fn team_flags_mark_shared_evaders() {
        assert_eq!(team_flags(&[0, 1, 0, 1], 2), vec![true; 4]);
        assert_eq!(team_flags(&[0, 1, 1], 2), vec![false, true, true]);
    }
}
