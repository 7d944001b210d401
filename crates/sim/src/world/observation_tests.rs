//! Tests of the observation encodings (`observation.rs`): every number of each layout by hand,
//! the rotation invariance of the egocentric one, the nearest-evader slots against a sort, and
//! the track block by hand.

use super::*;

fn s(x: f64, y: f64, v: f64, heading: f64) -> UavState {
    UavState { x, y, v, heading }
}

/// The scale of a field `width` x `height` with top speed 5, every evader in a slot and no
/// track block: what the tests vary is the field, the range and the encoding.
fn scale_of(width: f64, height: f64, comm_range: f64, encoding: ObservationEncoding) -> ObservationScale {
    ObservationScale {
        width,
        height,
        top_speed: 5.0,
        comm_range,
        encoding,
        evader_slots: 0,
        evader_track: false,
        curve_k: 40.0,
        length_scale: 0.0,
    }
}

/// Fills `d2` (n x n) with the squared distances between the pursuers, all in the game.
fn pursuer_distances2(pursuers: &[UavState], d2: &mut [f64]) {
    crate::env::scan_distances2(pursuers, &vec![true; pursuers.len()], d2);
}

/// Every pursuer's neighbour slots within `range` from the distance table `d2`.
fn neighbours_of(d2: &[f64], range: f64) -> Vec<[usize; NEIGHBOURS]> {
    let n = d2.len().isqrt();
    let beyond = f64::from_bits((range * range).to_bits() + 1);
    (0..n)
        .map(|i| crate::env::scan_neighbours(&d2[i * n..(i + 1) * n], i, beyond).0)
        .collect()
}

/// Every number of an observation within 1e-6 of the hand-computed one.
fn assert_slots(out: &[f32], expect: &[f32]) {
    for (k, (a, b)) in out.iter().zip(expect.iter()).enumerate() {
        assert!((a - b).abs() < 1e-6, "slot {k}: {a} vs {b}");
    }
}

fn directions_of(pursuers: &[UavState], evaders: &[UavState]) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); pursuers.len() + evaders.len()];
    heading_directions(pursuers, evaders, &mut out);
    out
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
        pursuer_active: &[true; 64][..d2.len().isqrt()],
        neighbours: &neighbours_of(&d2, 200.0),
        evader_grid: None,
        directions: &directions_of(&pursuers, &evaders),
        plans: &[],
    };
    let scale = scale_of(500.0, 500.0, 200.0, ObservationEncoding::Paper);
    assert_eq!(observation_dim(ObservationEncoding::Paper, 2), 25);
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
    assert_slots(&out, &expect);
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
        pursuer_active: &[true; 64][..d2.len().isqrt()],
        neighbours: &neighbours_of(&d2, 100.0),
        evader_grid: None,
        directions: &directions_of(&pursuers, &evaders),
        plans: &[],
    };
    let scale = scale_of(500.0, 500.0, 100.0, ObservationEncoding::Paper);
    let mut out = vec![7.0f32; observation_dim(ObservationEncoding::Paper, 2)];
    write_observation(&input, &scale, 0, &mut out);
    assert!(out[5..17].iter().all(|&x| x == 0.0));
    assert!(out[17..21].iter().all(|&x| x == 0.0));
    assert!(out[21..25].iter().any(|&x| x != 0.0));
    assert_eq!(out[4], 0.0);
}

#[test]
fn egocentric_features_by_hand() {
    // p0 at (100, 100) facing +y at 2 m/s; field 500 x 400, so L = 500.
    let pursuers = [s(100.0, 100.0, 2.0, PI / 2.0), s(130.0, 100.0, 1.0, PI)];
    // e0 is captured; e1 100 m straight ahead, flying +x (to p0's right).
    let evaders = [s(300.0, 300.0, 3.0, 0.0), s(100.0, 200.0, 4.0, 0.0)];
    let mut d2 = vec![0.0; 4];
    pursuer_distances2(&pursuers, &mut d2);
    let input = ObservationInput {
        pursuers: &pursuers,
        evaders: &evaders,
        evader_active: &[false, true],
        target: &[1, 1],
        team: &[true, true],
        pursuer_active: &[true; 64][..d2.len().isqrt()],
        neighbours: &neighbours_of(&d2, 100.0),
        evader_grid: None,
        directions: &directions_of(&pursuers, &evaders),
        plans: &[],
    };
    let scale = scale_of(500.0, 400.0, 100.0, ObservationEncoding::Egocentric);
    assert_eq!(observation_dim(ObservationEncoding::Egocentric, 2), 38);
    let mut out = vec![9.0f32; 38];
    write_observation(&input, &scale, 0, &mut out);
    #[rustfmt::skip]
    let expect: [f32; 38] = [
        // own: cos, sin heading, v / v_top, team, walls x / L, (W - x) / L, y / L, (H - y) / L
        0.0, 1.0, 0.4, 1.0, 0.2, 0.8, 0.2, 0.6,
        // p1, 30 m to the right, flying -x (toward p0's left), 1 m/s
        1.0, 0.06, 0.0, -1.0, 0.0, 0.2,
        // two empty neighbour slots
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        // own evader e1 first: ahead, 100 m, moving to the right at 4 m/s
        1.0, 0.2, 1.0, 0.0, 0.0, -0.8,
        // e0 captured: absent
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    assert_slots(&out, &expect);
}

#[test]
fn egocentric_encoding_does_not_depend_on_the_world_rotation() {
    // Rotating the whole scene by 90 degrees about the centre of a square field leaves
    // every relative feature unchanged (the wall distances permute, which is tested above).
    let rotate = |u: UavState| s(500.0 - u.y, u.x, u.v, u.heading + PI / 2.0);
    let p = [s(120.0, 80.0, 2.0, 0.3), s(200.0, 150.0, 1.5, -2.0)];
    let e = [s(320.0, 260.0, 4.0, 2.9), s(60.0, 400.0, 2.5, -0.7)];
    let scale = scale_of(500.0, 500.0, 250.0, ObservationEncoding::Egocentric);
    let obs_of = |p: &[UavState], e: &[UavState]| {
        let mut d2 = vec![0.0; 4];
        pursuer_distances2(p, &mut d2);
        let input = ObservationInput {
            pursuers: p,
            evaders: e,
            evader_active: &[true, true],
            target: &[0, 1],
            team: &[false, false],
            pursuer_active: &[true; 64][..d2.len().isqrt()],
            neighbours: &neighbours_of(&d2, 250.0),
            evader_grid: None,
            directions: &directions_of(p, e),
            plans: &[],
        };
        let mut out = vec![0.0f32; 38];
        write_observation(&input, &scale, 0, &mut out);
        out
    };
    let a = obs_of(&p, &e);
    let b = obs_of(&p.map(rotate), &e.map(rotate));
    for k in 8..38 {
        assert!((a[k] - b[k]).abs() < 1e-5, "feature {k}: {} vs {}", a[k], b[k]);
    }
}

proptest::proptest! {
    /// The scan with its register slots picks what sorting every in-range pursuer by
    /// (distance, index) picks; positions on a coarse grid make ties and pursuers exactly
    /// on the range common.
    #[test]
    fn nearest_neighbours_match_a_sort(
        cells in proptest::collection::vec((0u8..12, 0u8..12), 1..24),
        range_cells in 0u8..14,
    ) {
        let pursuers: Vec<UavState> = cells
            .iter()
            .map(|&(x, y)| s(f64::from(x) * 25.0, f64::from(y) * 25.0, 1.0, 0.0))
            .collect();
        let n = pursuers.len();
        let mut d2 = vec![0.0; n * n];
        pursuer_distances2(&pursuers, &mut d2);
        let active = [true];
        let (target, team) = (vec![0; n], vec![false; n]);
        let evaders = [s(0.0, 0.0, 1.0, 0.0)];
        let input = ObservationInput {
            pursuers: &pursuers,
            evaders: &evaders,
            evader_active: &active,
            target: &target,
            team: &team,
            pursuer_active: &[true; 64][..d2.len().isqrt()],
        neighbours: &neighbours_of(&d2, f64::from(range_cells) * 25.0),
        evader_grid: None,
            directions: &directions_of(&pursuers, &evaders),
            plans: &[],
        };
        let scale = scale_of(300.0, 300.0, f64::from(range_cells) * 25.0, ObservationEncoding::Egocentric);
        for i in 0..n {
            let range2 = scale.comm_range * scale.comm_range;
            let mut expect: Vec<(f64, usize)> = (0..n)
                .filter(|&j| j != i && d2[i * n + j] <= range2)
                .map(|j| (d2[i * n + j], j))
                .collect();
            expect.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut want = [usize::MAX; NEIGHBOURS];
            for (w, &(_, j)) in want.iter_mut().zip(&expect) {
                *w = j;
            }
            proptest::prop_assert_eq!(input.neighbours[i], want, "pursuer {}", i);
        }
    }

    /// `evader_slots = K`: the own evader, then what sorting the other active evaders by
    /// (distance, index) picks, then empty slots; and each slot holds exactly the numbers
    /// the every-evader layout writes for that evader (zeros when empty).
    #[test]
    fn nearest_evader_slots_match_a_sort(
        cells in proptest::collection::vec((0u8..8, 0u8..8, proptest::bool::weighted(0.8)), 1..20),
        own in 0usize..20,
        k in 1usize..=MAX_EVADER_SLOTS,
        encoding in proptest::sample::select(vec![ObservationEncoding::Paper, ObservationEncoding::Egocentric]),
    ) {
        let evaders: Vec<UavState> = cells
            .iter()
            .map(|&(x, y, _)| s(f64::from(x) * 40.0, f64::from(y) * 40.0, 3.0, 0.5))
            .collect();
        let active: Vec<bool> = cells.iter().map(|c| c.2).collect();
        let m = evaders.len();
        let own = own % m;
        let pursuers = [s(130.0, 170.0, 2.0, 1.0)];
        let input = ObservationInput {
            pursuers: &pursuers,
            evaders: &evaders,
            evader_active: &active,
            target: &[own],
            team: &[false],
            pursuer_active: &[true],
            neighbours: &[[usize::MAX; NEIGHBOURS]],
            evader_grid: None,
            directions: &directions_of(&pursuers, &evaders),
            plans: &[],
        };
        let mut expect: Vec<(f64, usize)> = (0..m)
            .filter(|&j| j != own && active[j])
            .map(|j| ((evaders[j].x - 130.0).powi(2) + (evaders[j].y - 170.0).powi(2), j))
            .collect();
        expect.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut want = vec![own];
        want.extend(expect.iter().take(k - 1).map(|e| e.1));
        want.resize(k, usize::MAX);
        let order = nearest_evader_order(&input, 0, k);
        proptest::prop_assert_eq!(&order[..k], &want[..]);

        let mut scale = scale_of(320.0, 320.0, 100.0, encoding);
        let (own_width, width) = block_sizes(encoding);
        let head = own_width + NEIGHBOURS * width;
        let mut all = vec![9.0f32; observation_dim(encoding, m)];
        write_observation(&input, &scale, 0, &mut all);
        scale.evader_slots = k;
        let mut near = vec![9.0f32; observation_dim(encoding, k)];
        write_observation(&input, &scale, 0, &mut near);
        proptest::prop_assert_eq!(&near[..head], &all[..head]);
        // The every-evader layout: own first, then the others in index order.
        let position = |j: usize| if j == own { 0 } else if j < own { j + 1 } else { j };
        for (slot, &j) in want.iter().enumerate() {
            let got = &near[head + slot * width..head + (slot + 1) * width];
            if j == usize::MAX {
                proptest::prop_assert!(got.iter().all(|&v| v == 0.0), "slot {} empty", slot);
            } else {
                let at = head + position(j) * width;
                proptest::prop_assert_eq!(got, &all[at..at + width], "slot {} (evader {})", slot, j);
            }
        }
    }
}

#[test]
fn track_block_by_hand() {
    // Three evaders: e0 started at (100, 100) heading east and is now 20 m left of that
    // line, turned by 0.3 rad; e1 started at the origin heading north and is 10 m to its
    // left (west), turned right by 0.2 rad; e2 fled 200 m off its line (capped at 3).
    // Pursuer 0 chases e1, so the slots read e1, e0, e2; with e0 captured its slot is 0.
    let pursuers = [s(250.0, 250.0, 2.0, 1.0)];
    let evaders = [
        s(150.0, 120.0, 3.0, 0.3),
        s(-10.0, 50.0, 3.0, PI / 2.0 - 0.2),
        s(0.0, 200.0, 3.0, 2.0),
    ];
    let plan = |x: f64, y: f64, heading: f64| EvaderPlan {
        strategy: crate::config::EvaderStrategy::Curve,
        start: [x, y],
        base_heading: heading,
    };
    let plans = [
        plan(100.0, 100.0, 0.0),
        plan(0.0, 0.0, PI / 2.0),
        plan(0.0, 0.0, 0.0),
    ];
    let mut d2 = vec![0.0; 1];
    pursuer_distances2(&pursuers, &mut d2);
    let scale = ObservationScale {
        evader_track: true,
        ..scale_of(500.0, 500.0, 200.0, ObservationEncoding::Egocentric)
    };
    let base = observation_dim(ObservationEncoding::Egocentric, 3);
    assert_eq!(track_dim(true, 3), 6);
    assert_eq!(track_dim(false, 3), 0);
    for (active, expect) in [
        (
            [true; 3],
            [0.25, (-0.2f64).sin(), 0.5, 0.3f64.sin(), 3.0, 2.0f64.sin()],
        ),
        (
            [false, true, true],
            [0.25, (-0.2f64).sin(), 0.0, 0.0, 3.0, 2.0f64.sin()],
        ),
    ] {
        let input = ObservationInput {
            pursuers: &pursuers,
            evaders: &evaders,
            evader_active: &active,
            target: &[1],
            team: &[false],
            pursuer_active: &[true; 64][..d2.len().isqrt()],
            neighbours: &neighbours_of(&d2, 200.0),
            evader_grid: None,
            directions: &directions_of(&pursuers, &evaders),
            plans: &plans,
        };
        let mut out = vec![9.0f32; base + 6];
        write_observation(&input, &scale, 0, &mut out);
        let expect = expect.map(|v| v as f32);
        assert_slots(&out[base..], &expect);
        // The block leaves the rest of the observation as it was without it.
        let mut plain = vec![9.0f32; base];
        let off = ObservationScale {
            evader_track: false,
            ..scale
        };
        write_observation(&input, &off, 0, &mut plain);
        assert_eq!(&out[..base], &plain[..]);
    }
}
