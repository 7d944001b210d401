//! A uniform grid over the plane for the spatial queries of a swarm's step (docs/design.md,
//! "Swarms"): the points within a radius, and the k nearest. Rebuilt from scratch every step
//! by a counting sort, so building is O(points + cells) and a query touches only the cells
//! near it, where a scan would touch every point.
//!
//! Every answer equals the brute-force scan's, ties included: distances are the same squared
//! differences, and the k nearest are ordered by (squared distance, index), the order the
//! scans over index order keep. The tests check both against brute force on random scenes.

/// Points binned into square cells; a point is an index with a position.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct SpatialGrid {
    cell: f64,
    inv_cell: f64,
    origin: [f64; 2],
    cols: usize,
    rows: usize,
    /// `start[c]..start[c + 1]` are cell c's entries in `entries`.
    start: Vec<u32>,
    /// (index, x, y) of every point, by cell, then by index within a cell.
    entries: Vec<(u32, f64, f64)>,
    /// The counting sort's next free slot of each cell, kept to reuse its allocation.
    #[serde(skip)]
    next: Vec<u32>,
}

/// Cells per point the grid may use at most (with a floor for tiny sets): a point far
/// outside the others makes the cells larger instead of the grid huge.
const CELLS_PER_POINT: usize = 4;

impl SpatialGrid {
    /// Bins `points` (index, x, y) into cells of side about `cell` (m): larger when the
    /// points are spread so far apart that the grid would pass `CELLS_PER_POINT` cells per
    /// point. `points` must come in ascending index order (the counting sort keeps it within
    /// each cell, which the k-nearest ties rely on).
    pub fn rebuild(&mut self, cell: f64, points: impl Iterator<Item = (usize, f64, f64)> + Clone) {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut count = 0;
        for (_, x, y) in points.clone() {
            lo = [lo[0].min(x), lo[1].min(y)];
            hi = [hi[0].max(x), hi[1].max(y)];
            count += 1;
        }
        self.entries.clear();
        if count == 0 {
            (self.cols, self.rows, self.origin, self.cell, self.inv_cell) = (1, 1, [0.0; 2], 1.0, 1.0);
            self.start.clear();
            self.start.extend([0, 0]);
            return;
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let budget = (CELLS_PER_POINT * count).max(64) as f64;
        let mut side = cell.max(f64::MIN_POSITIVE);
        // (w / side + 1) (h / side + 1) <= budget, solved for the smallest side that fits.
        while (w / side + 1.0) * (h / side + 1.0) > budget {
            side *= 2.0;
        }
        self.cell = side;
        self.inv_cell = 1.0 / side;
        self.origin = lo;
        self.cols = (w * self.inv_cell) as usize + 1;
        self.rows = (h * self.inv_cell) as usize + 1;
        let cells = self.cols * self.rows;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        for (_, x, y) in points.clone() {
            let c = self.cell_of(x, y);
            self.start[c + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.entries.resize(count, (0, 0.0, 0.0));
        self.next.clear();
        self.next.extend_from_slice(&self.start[..cells]);
        let mut previous = None;
        for (i, x, y) in points {
            debug_assert!(previous < Some(i), "points must come in ascending index order");
            previous = Some(i);
            let c = self.cell_of(x, y);
            self.entries[self.next[c] as usize] = (i as u32, x, y);
            self.next[c] += 1;
        }
    }

    /// The points binned.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no point is binned.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn cell_of(&self, x: f64, y: f64) -> usize {
        let (cx, cy) = self.coords(x, y);
        cy as usize * self.cols + cx as usize
    }

    /// The cell column and row of (x, y), clamped to the grid. Clamping at 0 first makes the
    /// truncating cast a floor (a call to libm's `floor` was a tenth of a swarm's step).
    #[inline(always)]
    fn coords(&self, x: f64, y: f64) -> (isize, isize) {
        let cx = ((x - self.origin[0]) * self.inv_cell).max(0.0) as isize;
        let cy = ((y - self.origin[1]) * self.inv_cell).max(0.0) as isize;
        (cx.min(self.cols as isize - 1), cy.min(self.rows as isize - 1))
    }

    /// Calls `f(index, squared distance)` for every point within `radius` of (x, y)
    /// (squared distance <= radius^2), in no set order.
    pub fn for_each_within(&self, x: f64, y: f64, radius: f64, mut f: impl FnMut(usize, f64)) {
        if self.entries.is_empty() {
            return;
        }
        let r2 = radius * radius;
        let (x0, y0) = self.coords(x - radius, y - radius);
        let (x1, y1) = self.coords(x + radius, y + radius);
        for cy in y0..=y1 {
            let row = cy as usize * self.cols;
            let (a, b) = (self.start[row + x0 as usize], self.start[row + x1 as usize + 1]);
            // Cells x0..=x1 of one row are contiguous in `entries`.
            for &(i, px, py) in &self.entries[a as usize..b as usize] {
                let d2 = (px - x).powi(2) + (py - y).powi(2);
                if d2 <= r2 {
                    f(i as usize, d2);
                }
            }
        }
    }

    /// Whether any point lies within `radius` of (x, y).
    pub fn any_within(&self, x: f64, y: f64, radius: f64) -> bool {
        let mut found = false;
        self.for_each_within(x, y, radius, |_, _| found = true);
        found
    }

    /// The up to `k` (at most `K`) nearest points to (x, y) with squared distance below
    /// `limit2` (use infinity for no limit) that `keep` accepts, ascending by (squared
    /// distance, index); `(usize::MAX, limit2)` fills the slots left. Rings of cells are searched outward until
    /// no cell left can hold a nearer point.
    pub fn nearest<const K: usize>(
        &self,
        x: f64,
        y: f64,
        limit2: f64,
        k: usize,
        keep: impl Fn(usize) -> bool,
    ) -> [(usize, f64); K] {
        assert!(k <= K, "nearest: k = {k} is more than the {K} slots");
        // (squared distance, index), so that tuples compare in the scans' order.
        let mut best = [(limit2, usize::MAX); K];
        if !self.entries.is_empty() && k > 0 {
            let (cols, rows) = (self.cols as isize, self.rows as isize);
            let (hx, hy) = self.coords(x, y);
            let scan = |best: &mut [(f64, usize); K], row: isize, a: isize, b: isize| {
                let row = row as usize * self.cols;
                let (s, e) = (self.start[row + a as usize], self.start[row + b as usize + 1]);
                for &(i, px, py) in &self.entries[s as usize..e as usize] {
                    let i = i as usize;
                    let d2 = (px - x).powi(2) + (py - y).powi(2);
                    // (d2, i) < the worst slot, spelled out: the tuple's partial order costs
                    // branches in the hottest loop of a swarm's step.
                    let worst = best[k - 1];
                    let better = d2 < worst.0 || (d2 == worst.0 && i < worst.1);
                    if d2 >= limit2 || !better || !keep(i) {
                        continue;
                    }
                    let mut at = k - 1;
                    while at > 0 && (d2, i) < best[at - 1] {
                        best[at] = best[at - 1];
                        at -= 1;
                    }
                    best[at] = (d2, i);
                }
            };
            // The first pass takes the 3 x 3 block around the home cell whole, a row at a
            // time (with cells of about the query's reach it is nearly always the last).
            for ring in 1..cols.max(rows).max(2) {
                let (x0, x1) = ((hx - ring).max(0), (hx + ring).min(cols - 1));
                let (y0, y1) = ((hy - ring).max(0), (hy + ring).min(rows - 1));
                for cy in y0..=y1 {
                    if ring == 1 || cy == hy - ring || cy == hy + ring {
                        // The ring's top or bottom row: all of it.
                        scan(&mut best, cy, x0, x1);
                    } else {
                        // Between them, the ring's two ends where they are in the grid.
                        if hx - ring >= 0 {
                            scan(&mut best, cy, hx - ring, hx - ring);
                        }
                        if hx + ring < cols {
                            scan(&mut best, cy, hx + ring, hx + ring);
                        }
                    }
                }
                // A point not yet seen lies beyond one of the searched block's open sides
                // (the others are the grid's edges): at least `open` from (x, y). Strictly
                // nearer than that, the worst slot cannot change, ties included.
                let mut open = f64::INFINITY;
                if x0 > 0 {
                    open = open.min(x - (self.origin[0] + x0 as f64 * self.cell));
                }
                if x1 < cols - 1 {
                    open = open.min(self.origin[0] + (x1 + 1) as f64 * self.cell - x);
                }
                if y0 > 0 {
                    open = open.min(y - (self.origin[1] + y0 as f64 * self.cell));
                }
                if y1 < rows - 1 {
                    open = open.min(self.origin[1] + (y1 + 1) as f64 * self.cell - y);
                }
                // Less a hair for the rounding of a point's cell near a cell boundary.
                let open = (open - 1e-9 * self.cell).max(0.0);
                if open == f64::INFINITY || best[k - 1].0 < open * open {
                    break;
                }
            }
        }
        best.map(|(d2, i)| (i, d2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn grid_of(points: &[(f64, f64)], cell: f64) -> SpatialGrid {
        let mut g = SpatialGrid::default();
        g.rebuild(cell, points.iter().enumerate().map(|(i, &(x, y))| (i, x, y)));
        g
    }

    fn brute_nearest<const K: usize>(
        points: &[(f64, f64)],
        x: f64,
        y: f64,
        limit2: f64,
        keep: impl Fn(usize) -> bool,
    ) -> [(usize, f64); K] {
        let mut all: Vec<(f64, usize)> = points
            .iter()
            .enumerate()
            .map(|(i, &(px, py))| ((px - x).powi(2) + (py - y).powi(2), i))
            .filter(|&(d2, i)| d2 < limit2 && keep(i))
            .collect();
        all.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut best = [(usize::MAX, limit2); K];
        for (slot, &(d2, i)) in best.iter_mut().zip(&all) {
            *slot = (i, d2);
        }
        best
    }

    fn scene() -> impl Strategy<Value = (Vec<(f64, f64)>, f64, f64, f64, f64)> {
        (
            // Clustered points, some on a lattice so that distances tie.
            prop::collection::vec((0u32..40, 0u32..40, 0.0f64..1.0), 0..80),
            -50.0f64..450.0,
            -50.0f64..450.0,
            1.0f64..200.0,
            5.0f64..150.0,
        )
            .prop_map(|(raw, x, y, radius, cell)| {
                let points = raw
                    .into_iter()
                    .map(|(a, b, jitter)| {
                        if jitter < 0.5 {
                            (a as f64 * 10.0, b as f64 * 10.0)
                        } else {
                            (a as f64 * 10.0 + jitter * 7.0, b as f64 * 10.0 - jitter * 3.0)
                        }
                    })
                    .collect();
                (points, x, y, radius, cell)
            })
    }

    proptest! {
        #[test]
        fn within_equals_brute_force((points, x, y, radius, cell) in scene()) {
            let g = grid_of(&points, cell);
            let mut got = Vec::new();
            g.for_each_within(x, y, radius, |i, d2| got.push((i, d2)));
            got.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let want: Vec<(usize, f64)> = points
                .iter()
                .enumerate()
                .map(|(i, &(px, py))| (i, (px - x).powi(2) + (py - y).powi(2)))
                .filter(|&(_, d2)| d2 <= radius * radius)
                .collect();
            prop_assert_eq!(got, want);
            prop_assert_eq!(g.any_within(x, y, radius), points.iter().any(|&(px, py)| (px - x).powi(2) + (py - y).powi(2) <= radius * radius));
        }

        #[test]
        fn nearest_equals_brute_force((points, x, y, radius, cell) in scene(), skip in 0usize..5) {
            let g = grid_of(&points, cell);
            let keep = |i: usize| i % 5 != skip;
            prop_assert_eq!(g.nearest::<3>(x, y, f64::INFINITY, 3, keep), brute_nearest::<3>(&points, x, y, f64::INFINITY, keep));
            let limit2 = radius * radius;
            prop_assert_eq!(g.nearest::<4>(x, y, limit2, 4, keep), brute_nearest::<4>(&points, x, y, limit2, keep));
            let two = brute_nearest::<2>(&points, x, y, limit2, keep);
            let mut want = [(usize::MAX, limit2); 5];
            want[..2].copy_from_slice(&two);
            prop_assert_eq!(g.nearest::<5>(x, y, limit2, 2, keep), want);
            prop_assert_eq!(g.nearest::<1>(x, y, limit2, 1, |_| true), brute_nearest::<1>(&points, x, y, limit2, |_| true));
        }
    }

    #[test]
    fn a_far_point_widens_the_cells_instead_of_growing_the_grid() {
        let g = grid_of(&[(0.0, 0.0), (1e7, 1e7), (5.0, 5.0)], 1.0);
        assert!(g.cols * g.rows <= 64, "{} x {} cells", g.cols, g.rows);
        assert_eq!(
            g.nearest::<2>(1.0, 1.0, f64::INFINITY, 2, |_| true).map(|b| b.0),
            [0, 2]
        );
    }

    #[test]
    fn an_empty_grid_finds_nothing() {
        let g = grid_of(&[], 10.0);
        assert!(!g.any_within(0.0, 0.0, 1e9));
        assert_eq!(
            g.nearest::<2>(0.0, 0.0, f64::INFINITY, 2, |_| true),
            [(usize::MAX, f64::INFINITY); 2]
        );
    }
}
