//! The rules of the game on hand-placed states: captures exactly at the radius, exits exactly
//! at the boundary, success, failure, truncation, frozen captured evaders, every reward term,
//! and refused actions; the paper's rules and the project's (sub-team capture credit, team
//! exit penalty, re-allocation after a capture) side by side.

use pursuit_sim::config::StrategyChoice;
use pursuit_sim::trajectory::TrajectoryWriter;
use pursuit_sim::{
    AgentId, CaptureCredit, DistanceShaping, EvaderStrategy, ExitPenaltyScope, ObservationEncoding, Outcome,
    PursuitEnv, ScenarioConfig, ShapingTarget, SimError, UavState,
};
use std::f64::consts::PI;

/// n pursuers vs m straight evaders whose speed never changes (a_v range [0, 0]), so every
/// step is predictable by hand; the paper's own rules: r_final to the captor, r_bound for
/// one's own exit and one's own evader's, the reset allocation kept, Fig. 10's layout.
fn scenario(n: usize, m: usize) -> ScenarioConfig {
    let mut cfg = ScenarioConfig::paper(n, m);
    cfg.evaders.a_v_range = [0.0, 0.0];
    cfg.evader_strategy.kind = StrategyChoice::Straight;
    cfg.reward.capture_credit = CaptureCredit::Captor;
    cfg.reward.exit_penalty_scope = ExitPenaltyScope::Own;
    cfg.allocation.reallocate_after_capture = false;
    cfg.observation.encoding = ObservationEncoding::Paper;
    cfg.validate().unwrap();
    cfg
}

/// The same with the project's defaults for the rules the paper leaves open.
fn project_scenario(n: usize, m: usize) -> ScenarioConfig {
    let mut cfg = ScenarioConfig::paper(n, m);
    cfg.evaders.a_v_range = [0.0, 0.0];
    cfg.evader_strategy.kind = StrategyChoice::Straight;
    cfg.validate().unwrap();
    cfg
}

fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
    UavState { x, y, v, heading }
}

/// Normalised action that keeps speed and heading (a_v = 0, a_alpha = 0).
const COAST: [f32; 2] = [0.0, 0.0];

fn placed(cfg: ScenarioConfig, pursuers: &[UavState], evaders: &[UavState]) -> PursuitEnv {
    let mut env = PursuitEnv::new(cfg).unwrap();
    env.set_states(pursuers, evaders, &vec![EvaderStrategy::Straight; evaders.len()])
        .unwrap();
    env
}

#[test]
fn capture_happens_exactly_at_the_radius_and_not_beyond() {
    // After one step: pursuer at (102, 100), evader at (132, 100): exactly d_E = 30 apart.
    let cfg = scenario(1, 1);
    assert_eq!(cfg.sensing.capture_radius, 30.0);
    let mut env = placed(
        cfg.clone(),
        &[uav(100.0, 100.0, 2.0, 0.0)],
        &[uav(130.0, 100.0, 2.0, 0.0)],
    );
    let step = env.step(&[COAST]).unwrap();
    assert_eq!(env.pursuers()[0].x, 102.0);
    assert_eq!(env.evaders()[0].x, 132.0);
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(step.info.outcome, Outcome::Success);
    assert!(step.terminated && !step.truncated);
    assert_eq!(step.info.reward_terms[0].capture, 20.0);

    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 2.0, 0.0)],
        &[uav(130.001, 100.0, 2.0, 0.0)],
    );
    let step = env.step(&[COAST]).unwrap();
    assert!(step.info.captured.is_empty());
    assert_eq!(step.info.outcome, Outcome::Running);
    assert_eq!(step.info.reward_terms[0].capture, 0.0);
}

#[test]
fn the_boundary_belongs_to_the_field_and_crossing_it_fails() {
    let cfg = scenario(2, 1);
    // p0 heads west and lands exactly on x = 0 (cos(pi) = -1), then leaves.
    let mut env = placed(
        cfg,
        &[uav(2.0, 250.0, 2.0, PI), uav(300.0, 300.0, 1.0, PI / 2.0)],
        &[uav(400.0, 100.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(env.pursuers()[0].x, 0.0);
    assert_eq!(step.info.outcome, Outcome::Running);
    assert!(step.info.out_of_bounds.is_empty());
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.out_of_bounds, vec![AgentId::Pursuer(0)]);
    assert_eq!(step.info.outcome, Outcome::Failure);
    assert!(step.terminated && !step.truncated);
    assert_eq!(step.info.reward_terms[0].boundary, -20.0);
    assert_eq!(step.info.reward_terms[1].boundary, 0.0);
    assert_eq!(env.step(&[COAST, COAST]), Err(SimError::EpisodeOver));
}

#[test]
fn an_evader_leaving_fails_and_costs_its_pursuers_only() {
    let cfg = scenario(3, 2);
    // e1 flies east from x = 499 and leaves. Allocation decides who hunts e1.
    let mut env = placed(
        cfg,
        &[
            uav(100.0, 100.0, 1.0, 0.0),
            uav(400.0, 250.0, 1.0, PI / 2.0),
            uav(100.0, 400.0, 1.0, 0.0),
        ],
        &[uav(100.0, 250.0, 2.0, PI / 2.0), uav(499.0, 250.0, 2.0, 0.0)],
    );
    let hunters_of_e1: Vec<usize> = env.allocation().pursuers_of(1).collect();
    assert!(!hunters_of_e1.is_empty());
    let step = env.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.out_of_bounds, vec![AgentId::Evader(1)]);
    assert_eq!(step.info.outcome, Outcome::Failure);
    for i in 0..3 {
        let expected = if hunters_of_e1.contains(&i) { -20.0 } else { 0.0 };
        assert_eq!(step.info.reward_terms[i].boundary, expected, "pursuer {i}");
    }
}

#[test]
fn captured_evader_is_inactive_frozen_and_ends_its_pursuers_shaping() {
    let cfg = scenario(2, 2);
    // p0 is right behind e0 and catches it at once; e1 is far away.
    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 2.0, 0.0), uav(300.0, 400.0, 1.0, 0.0)],
        &[uav(110.0, 100.0, 2.0, PI / 2.0), uav(400.0, 100.0, 2.0, PI / 2.0)],
    );
    assert_eq!(env.allocation().target, vec![0, 1]);
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(step.info.outcome, Outcome::Running);
    assert_eq!(env.evader_active(), &[false, true]);
    let frozen = env.evaders()[0];
    for _ in 0..5 {
        let step = env.step(&[COAST, COAST]).unwrap();
        assert_eq!(env.evaders()[0], frozen);
        let t = step.info.reward_terms[0];
        assert_eq!((t.distance, t.alignment, t.capture), (0.0, 0.0, 0.0));
        assert_ne!(step.info.reward_terms[1].distance, 0.0);
        // The captured evader's observation slot (p0's first evader block) is zero.
        assert!(step.observations[0][17..21].iter().all(|&x| x == 0.0));
    }
}

#[test]
fn failure_outranks_success_in_the_same_step() {
    let cfg = scenario(2, 1);
    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 2.0, 0.0), uav(499.0, 300.0, 2.0, 0.0)],
        &[uav(110.0, 100.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(step.info.outcome, Outcome::Failure);
}

#[test]
fn step_limit_truncates_without_terminating() {
    let mut cfg = scenario(1, 1);
    cfg.episode.max_steps = 3;
    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 1.0, PI / 2.0)],
        &[uav(400.0, 100.0, 2.0, PI / 2.0)],
    );
    for _ in 0..2 {
        let step = env.step(&[COAST]).unwrap();
        assert!(!step.terminated && !step.truncated);
    }
    let step = env.step(&[COAST]).unwrap();
    assert!(step.truncated && !step.terminated);
    assert_eq!(step.info.outcome, Outcome::Truncated);
}

#[test]
fn distance_and_alignment_terms_match_hand_computation() {
    let cfg = scenario(1, 1);
    let (beta, gamma) = (cfg.reward.distance_weight, cfg.reward.alignment_weight);
    // Pursuer (100, 100) heading 0 at 2 m/s -> (102, 100). Evader (200, 200) heading pi/2
    // at 2 m/s -> (200, 202). Before: |(100, 100)|, after: |(98, 102)|.
    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 2.0, 0.0)],
        &[uav(200.0, 200.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST]).unwrap();
    let t = step.info.reward_terms[0];
    let before = (100.0f64 * 100.0 * 2.0).sqrt();
    let after = (98.0f64 * 98.0 + 102.0 * 102.0).sqrt();
    assert!((t.distance - beta * (before - after)).abs() < 1e-9);
    assert!((t.alignment - gamma * 98.0 / after).abs() < 1e-9);
    assert_eq!((t.capture, t.boundary, t.team, t.danger), (0.0, 0.0, 0.0, 0.0));
    assert!((step.rewards[0] as f64 - t.total()).abs() < 1e-5);
}

#[test]
fn team_bonus_is_paid_once_when_the_whole_sub_team_closes_in() {
    let cfg = scenario(2, 1);
    assert_eq!(cfg.sensing.team_radius, 60.0);
    // Both pursuers share e0 (n = 2, m = 1). p0 is within 60 m of e0; p1 comes within range
    // after a few steps.
    let mut env = placed(
        cfg,
        &[uav(200.0, 250.0, 1.0, PI / 2.0), uav(250.0, 180.0, 2.5, PI / 2.0)],
        &[uav(250.0, 250.0, 2.0, PI / 2.0)],
    );
    assert_eq!(env.allocation().team, vec![true, true]);
    let mut paid = Vec::new();
    for t in 1..=20 {
        let step = env.step(&[COAST, COAST]).unwrap();
        if step.info.reward_terms[0].team != 0.0 {
            assert_eq!(step.info.reward_terms[0].team, 10.0);
            assert_eq!(step.info.reward_terms[1].team, 10.0);
            paid.push(t);
        }
        if step.info.outcome.is_done() {
            break;
        }
    }
    assert_eq!(paid.len(), 1, "paid at steps {paid:?}");
}

#[test]
fn danger_term_and_collisions_from_a_close_pair() {
    let cfg = scenario(2, 1);
    // Two pursuers 10 m apart flying in parallel: half way between d_danger = 5 and
    // d_safe = 15 -> -10 each; no collision (not within 5 m).
    let mut env = placed(
        cfg.clone(),
        &[uav(100.0, 100.0, 1.0, PI / 2.0), uav(110.0, 100.0, 1.0, PI / 2.0)],
        &[uav(400.0, 400.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST, COAST]).unwrap();
    assert!((step.info.reward_terms[0].danger + 10.0).abs() < 1e-9);
    assert!((step.info.reward_terms[1].danger + 10.0).abs() < 1e-9);
    assert_eq!(step.info.collisions, 0);
    // 4 m apart: full penalty and one collision, counted once while they stay close.
    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 1.0, PI / 2.0), uav(104.0, 100.0, 1.0, PI / 2.0)],
        &[uav(400.0, 400.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.reward_terms[0].danger, -20.0);
    assert_eq!(step.info.collisions, 1);
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.collisions, 0);
}

#[test]
fn capture_bonus_goes_to_the_capturing_team_member_only() {
    // p0 and p1 share e0 (n = 2, m = 1); only p0 is within d_E when e0 is caught.
    let cfg = scenario(2, 1);
    let mut env = placed(
        cfg,
        &[uav(100.0, 100.0, 1.0, 0.0), uav(200.0, 100.0, 1.0, PI / 2.0)],
        &[uav(110.0, 100.0, 2.0, PI / 2.0)],
    );
    assert_eq!(env.allocation().target, vec![0, 0]);
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(step.info.outcome, Outcome::Success);
    assert_eq!(step.info.reward_terms[0].capture, 20.0);
    assert_eq!(step.info.reward_terms[1].capture, 0.0);
}

#[test]
fn non_finite_and_misshapen_actions_are_refused_by_name() {
    let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
    env.reset(3);
    let before = env.pursuers().to_vec();
    let err = env.step(&[COAST, [0.0, f32::NAN], COAST, COAST]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "action a_alpha of pursuer p1 in env 0 is NaN; actions must be finite"
    );
    let err = env.step(&[COAST, COAST]).unwrap_err();
    assert!(matches!(err, SimError::ActionLength { expected: 8, got: 4 }));
    assert_eq!(env.pursuers(), &before[..], "a refused action moves nothing");
    assert_eq!(env.t(), 0);
}

#[test]
fn api_dimensions_and_ids() {
    let env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
    assert_eq!(env.agents(), vec!["p0", "p1", "p2", "p3"]);
    assert_eq!(
        env.observation_dim(),
        38,
        "egocentric by default: 8 + 3 x 6 + 2 x 6"
    );
    assert_eq!(env.action_dim(), 2);
    assert_eq!(env.action_bounds(), (-1.0, 1.0));
    assert_eq!(PursuitEnv::new(scenario(4, 2)).unwrap().observation_dim(), 25);
    use pursuit_sim::observation::global_state_dim;
    assert_eq!(global_state_dim(ObservationEncoding::Paper, 4, 2), 100);
    assert_eq!(global_state_dim(ObservationEncoding::Egocentric, 4, 2), 152);
}

#[test]
fn sub_team_credit_pays_every_pursuer_on_the_captured_evader() {
    // As above, but with the project's rule: both members of e0's sub-team earn r_final.
    let mut env = placed(
        project_scenario(2, 1),
        &[uav(100.0, 100.0, 1.0, 0.0), uav(200.0, 100.0, 1.0, PI / 2.0)],
        &[uav(110.0, 100.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(step.info.reward_terms[0].capture, 20.0);
    assert_eq!(step.info.reward_terms[1].capture, 20.0);
}

#[test]
fn team_credit_pays_every_pursuer_for_every_capture() {
    // p0 is on top of e0; e1 is far from everyone, so its own pursuers capture nothing.
    let pursuers = [
        uav(100.0, 100.0, 1.0, 0.0),
        uav(400.0, 300.0, 1.0, PI / 2.0),
        uav(350.0, 400.0, 1.0, 0.0),
    ];
    let evaders = [uav(110.0, 100.0, 2.0, PI / 2.0), uav(400.0, 420.0, 2.0, 0.0)];
    let mut sub_team = placed(project_scenario(3, 2), &pursuers, &evaders);
    let off_e0: Vec<usize> = (0..3).filter(|&i| sub_team.allocation().target[i] != 0).collect();
    assert!(!off_e0.is_empty(), "the placement must leave a pursuer off e0");
    let step = sub_team.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    for &i in &off_e0 {
        assert_eq!(
            step.info.reward_terms[i].capture, 0.0,
            "sub-team rule, pursuer {i}"
        );
    }
    let mut cfg = project_scenario(3, 2);
    cfg.reward.capture_credit = CaptureCredit::Team;
    let mut team = placed(cfg.clone(), &pursuers, &evaders);
    let step = team.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    for i in 0..3 {
        assert_eq!(step.info.reward_terms[i].capture, 20.0, "team rule, pursuer {i}");
    }
    // Two captures in one step pay everyone twice.
    let both = [uav(355.0, 400.0, 2.0, 0.0), evaders[0]];
    let mut team = placed(cfg, &pursuers, &both);
    let step = team.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.captured.len(), 2);
    for i in 0..3 {
        assert_eq!(step.info.reward_terms[i].capture, 40.0, "pursuer {i}");
    }
}

/// The project's rules with potential-based r_d (gamma_s 0.98).
fn potential_scenario(n: usize, m: usize) -> ScenarioConfig {
    let mut cfg = project_scenario(n, m);
    cfg.reward.distance_shaping = DistanceShaping::Potential;
    cfg.validate().unwrap();
    cfg
}

fn gap(a: &UavState, b: &UavState) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
}

#[test]
fn potential_shaping_pays_beta_dis_minus_gamma_dis_next() {
    // A step inside the game: r_d = beta (dis - gamma_s dis_next), by hand 100 - 0.98 * 101.
    let mut env = placed(
        potential_scenario(1, 1),
        &[uav(100.0, 100.0, 1.0, 0.0)],
        &[uav(200.0, 100.0, 2.0, 0.0)],
    );
    let step = env.step(&[COAST]).unwrap();
    assert_eq!(step.info.outcome, Outcome::Running);
    assert!((step.info.reward_terms[0].distance - (100.0 - 0.98 * 101.0)).abs() < 1e-9);

    // A failure ends the game: Phi(s') = 0 and r_d = beta dis, 100.
    let mut env = placed(
        potential_scenario(1, 1),
        &[uav(100.0, 100.0, 1.0, 0.0)],
        &[uav(200.0, 499.0, 2.0, PI / 2.0)],
    );
    let step = env.step(&[COAST]).unwrap();
    assert_eq!(step.info.outcome, Outcome::Failure);
    let before = (100.0f64).hypot(399.0);
    assert!((step.info.reward_terms[0].distance - before).abs() < 1e-9);
}

#[test]
fn potential_shaping_follows_the_reallocation_after_a_capture() {
    // p0 captures e0 at once; the re-allocation sends both pursuers to e1, so p0's Phi(s')
    // is its distance to e1, p1's unchanged target too.
    let pursuers = [uav(100.0, 100.0, 1.0, 0.0), uav(300.0, 300.0, 1.0, 0.0)];
    let evaders = [uav(110.0, 100.0, 2.0, PI / 2.0), uav(300.0, 400.0, 2.0, 0.0)];
    let mut env = placed(potential_scenario(2, 2), &pursuers, &evaders);
    let own: Vec<usize> = env.allocation().target.to_vec();
    assert_eq!(own, vec![0, 1]);
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(env.allocation().target, &[1, 1]);
    let (p, e) = (env.pursuers(), env.evaders());
    let p0 = gap(&pursuers[0], &evaders[0]) - 0.98 * gap(&p[0], &e[1]);
    let p1 = gap(&pursuers[1], &evaders[1]) - 0.98 * gap(&p[1], &e[1]);
    assert!((step.info.reward_terms[0].distance - p0).abs() < 1e-9);
    assert!((step.info.reward_terms[1].distance - p1).abs() < 1e-9);
}

#[test]
fn potential_shaping_telescopes_over_whole_episodes() {
    // sum_t gamma^t r_d,t = -Phi(s_0) + gamma^T Phi(s_T) = beta dis_0 - gamma^T beta dis_T
    // (dis_T = 0 after a termination): the same for every policy from the same start, which
    // is what keeps the best policy unchanged.
    use rand::{Rng, SeedableRng};
    let mut cfg = ScenarioConfig::paper(4, 2);
    cfg.reward.distance_shaping = DistanceShaping::Potential;
    cfg.reward.distance_weight = 0.7;
    cfg.reward.shaping_discount = 0.95;
    cfg.episode.max_steps = 60;
    let mut env = PursuitEnv::new(cfg).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut outcomes = std::collections::BTreeSet::new();
    let potential = |env: &PursuitEnv| -> Vec<f64> {
        (0..4)
            .map(|i| {
                let j = env.allocation().target[i];
                if env.evader_active()[j] {
                    -0.7 * gap(&env.pursuers()[i], &env.evaders()[j])
                } else {
                    0.0
                }
            })
            .collect()
    };
    for seed in 0..40 {
        env.reset(seed);
        let start = potential(&env);
        let mut sum = [0.0f64; 4];
        let mut discount = 1.0;
        loop {
            let actions: Vec<[f32; 2]> = (0..4)
                .map(|_| [rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0)])
                .collect();
            let step = env.step(&actions).unwrap();
            for (s, t) in sum.iter_mut().zip(&step.info.reward_terms) {
                *s += discount * t.distance;
            }
            discount *= 0.95;
            if step.info.outcome.is_done() {
                outcomes.insert(step.info.outcome.name());
                let end = if step.info.outcome.truncated() {
                    potential(&env)
                } else {
                    vec![0.0; 4]
                };
                for i in 0..4 {
                    // discount is now gamma^T.
                    let expected = -start[i] + discount * end[i];
                    assert!(
                        (sum[i] - expected).abs() < 1e-6 * (1.0 + expected.abs()),
                        "seed {seed}, pursuer {i}: {} vs {expected}",
                        sum[i]
                    );
                }
                break;
            }
        }
    }
    assert!(
        outcomes.contains("failure") && outcomes.contains("truncated"),
        "{outcomes:?}"
    );
}

#[test]
fn exit_aware_shaping_measures_against_the_evader_about_to_leave() {
    // p0 heads east between e1 below it, allocated to it and flying up (it leaves the top
    // edge in 175 s), and e0 above it flying down (it leaves the bottom edge in 150 s), both
    // within its reach: the exit-aware target is e0.
    let pursuers = [uav(250.0, 200.0, 2.5, 0.0), uav(50.0, 450.0, 2.5, 0.0)];
    let evaders = [
        uav(250.0, 300.0, 2.0, -PI / 2.0),
        uav(250.0, 150.0, 2.0, PI / 2.0),
    ];
    for rule in [ShapingTarget::Allocated, ShapingTarget::ExitAware] {
        let mut cfg = project_scenario(2, 2);
        cfg.reward.shaping_target = rule;
        cfg.validate().unwrap();
        let mut env = placed(cfg, &pursuers, &evaders);
        let own: Vec<usize> = env.allocation().target.to_vec();
        assert_eq!(own[0], 1, "the placement must tell the two rules apart");
        let step = env.step(&[COAST, COAST]).unwrap();
        let closed =
            |i: usize, j: usize| gap(&pursuers[i], &evaders[j]) - gap(&env.pursuers()[i], &env.evaders()[j]);
        match rule {
            ShapingTarget::Allocated => {
                for (i, &j) in own.iter().enumerate() {
                    assert!(
                        (step.info.reward_terms[i].distance - closed(i, j)).abs() < 1e-9,
                        "pursuer {i}"
                    );
                }
            }
            ShapingTarget::ExitAware => {
                assert!((step.info.reward_terms[0].distance - closed(0, 0)).abs() < 1e-9);
                assert!(
                    (closed(0, 0) - closed(0, 1)).abs() > 0.01,
                    "the two evaders must differ"
                );
            }
        }
    }
    let mut cfg = project_scenario(2, 2);
    cfg.reward.shaping_target = ShapingTarget::ExitAware;
    cfg.reward.distance_shaping = DistanceShaping::Potential;
    let msg = cfg.validate().unwrap_err().to_string();
    assert!(msg.contains("reward.shaping_target"), "{msg}");
}

#[test]
fn team_exit_scope_charges_every_pursuer_for_every_exit() {
    // Same placement as the evader-exit test: e1 leaves; now all three pursuers pay.
    let mut env = placed(
        project_scenario(3, 2),
        &[
            uav(100.0, 100.0, 1.0, 0.0),
            uav(400.0, 250.0, 1.0, PI / 2.0),
            uav(100.0, 400.0, 1.0, 0.0),
        ],
        &[uav(100.0, 250.0, 2.0, PI / 2.0), uav(499.0, 250.0, 2.0, 0.0)],
    );
    let step = env.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.out_of_bounds, vec![AgentId::Evader(1)]);
    for i in 0..3 {
        assert_eq!(step.info.reward_terms[i].boundary, -20.0, "pursuer {i}");
    }
    // A pursuer and an evader leaving together cost everyone both penalties.
    let mut env = placed(
        project_scenario(2, 1),
        &[uav(1.0, 250.0, 2.0, PI), uav(300.0, 300.0, 1.0, PI / 2.0)],
        &[uav(499.0, 100.0, 2.0, 0.0)],
    );
    let step = env.step(&[COAST, COAST]).unwrap();
    assert_eq!(step.info.out_of_bounds.len(), 2);
    assert_eq!(step.info.reward_terms[0].boundary, -40.0);
    assert_eq!(step.info.reward_terms[1].boundary, -40.0);
}

/// Best assignment value among `active` evaders by enumeration (each pursuer one active
/// evader, each active evader at least one pursuer).
fn brute_force_value(adv: &[f64], n: usize, m: usize, active: &[bool]) -> f64 {
    let cols: Vec<usize> = (0..m).filter(|&j| active[j]).collect();
    let k = cols.len();
    let mut best = f64::NEG_INFINITY;
    for code in 0..k.pow(n as u32) {
        let choice: Vec<usize> = (0..n).map(|i| cols[(code / k.pow(i as u32)) % k]).collect();
        if cols.iter().all(|j| choice.contains(j)) {
            best = best.max((0..n).map(|i| adv[i * m + choice[i]]).sum());
        }
    }
    best
}

/// 4 pursuers and 3 evaders placed so that p0 catches e0 in the first step and the others
/// are far from everything.
fn four_versus_three(cfg: ScenarioConfig) -> PursuitEnv {
    placed(
        cfg,
        &[
            uav(100.0, 100.0, 2.0, 0.0),
            uav(300.0, 400.0, 1.0, 0.0),
            uav(420.0, 300.0, 1.5, PI),
            uav(250.0, 250.0, 2.5, 1.0),
        ],
        &[
            uav(110.0, 100.0, 2.0, PI / 2.0),
            uav(400.0, 100.0, 2.0, PI / 2.0),
            uav(200.0, 420.0, 3.0, -PI / 2.0),
        ],
    )
}

#[test]
fn after_a_capture_the_allocation_is_rerun_among_active_evaders() {
    // 4 pursuers, 3 evaders; p0 catches e0 at once. Afterwards every pursuer hunts e1 or e2,
    // the assignment is optimal by brute force, and the trajectory line says so.
    let mut env = four_versus_three(project_scenario(4, 3));
    let mut writer = TrajectoryWriter::new(Vec::new());
    let step = env.step(&[COAST; 4]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert!(env.reallocated_now());
    writer.step(&env).unwrap();
    let alloc = env.allocation().clone();
    assert!(alloc.target.iter().all(|&j| j != 0), "{:?}", alloc.target);
    assert!(alloc.target.contains(&1) && alloc.target.contains(&2));
    let chosen: f64 = (0..4).map(|i| alloc.advantage_of(i, alloc.target[i])).sum();
    let best = brute_force_value(&alloc.advantage, 4, 3, &[false, true, true]);
    assert!(
        (chosen - best).abs() < 1e-9,
        "chosen {chosen}, brute force {best}"
    );
    // The advantage matrix is recomputed from the post-step positions.
    let p = env.pursuers()[1];
    let e = env.evaders()[2];
    let circle = pursuit_sim::allocation::apollonius_circle([p.x, p.y], p.v, [e.x, e.y], e.v);
    let x = pursuit_sim::allocation::advantage(env.config().allocation.rule, [p.x, p.y], &circle);
    assert!((alloc.advantage_of(1, 2) - x).abs() < 1e-9);
    // p0's first evader slot is its new evader, present.
    assert_eq!(step.observations[0][8], 1.0);
    let line = String::from_utf8(writer.finish().unwrap()).unwrap();
    let value: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    let entries = value["allocation"].as_array().expect("an allocation array");
    assert_eq!(entries.len(), 4);
    for (i, entry) in entries.iter().enumerate() {
        assert_eq!(entry["id"], format!("p{i}"));
        assert_eq!(entry["target"], format!("e{}", alloc.target[i]));
        assert_eq!(entry["team"], alloc.team[i]);
    }
    // The next step re-runs nothing and its line carries no allocation.
    let mut writer = TrajectoryWriter::new(Vec::new());
    env.step(&[COAST; 4]).unwrap();
    assert!(!env.reallocated_now());
    writer.step(&env).unwrap();
    let line = String::from_utf8(writer.finish().unwrap()).unwrap();
    assert!(!line.contains("allocation"));
}

#[test]
fn the_reset_rule_keeps_the_allocation_after_a_capture() {
    let mut cfg = project_scenario(4, 3);
    cfg.allocation.reallocate_after_capture = false;
    let mut env = four_versus_three(cfg);
    let before = env.allocation().target.clone();
    env.step(&[COAST; 4]).unwrap();
    assert!(!env.reallocated_now());
    assert_eq!(env.allocation().target, before);
}

#[test]
fn evader_slots_fix_the_observation_size_for_any_m() {
    // observation.evader_slots = 2: the own evader and the nearest other, so 8 + 18 + 12 = 38
    // numbers per pursuer (egocentric) whatever m is, and a step writes that many.
    for m in [1, 2, 5, 9] {
        let mut cfg = ScenarioConfig::paper(9, m);
        cfg.observation.evader_slots = 2;
        let mut env = PursuitEnv::new(cfg).unwrap();
        assert_eq!(env.observation_dim(), 38, "m = {m}");
        let obs = env.reset(3);
        assert!(obs.iter().all(|o| o.len() == 38));
        let step = env.step(&[[1.0, 0.0]; 9]).unwrap();
        assert!(step.observations.iter().all(|o| o.len() == 38));
        if m == 1 {
            // One evader: the second slot stays empty.
            assert!(obs.iter().all(|o| o[32..38].iter().all(|&v| v == 0.0)));
        }
    }
}

#[test]
fn evader_track_is_zero_for_straight_and_follows_the_curve() {
    // observation.evader_track adds 2 numbers per evader slot (38 + 4 = 42 for 4-vs-2). A
    // straight evader never leaves its line or turns, so its pair stays 0; a curving one
    // turns to the slope cos((s - m_c) / k_c) = sin(s / k_c) (eqs. 12-15, m_c = k_c pi / 2),
    // which takes it k_c (1 - cos(s / k_c)) off its line: the first number stays within
    // [0, 2] on the turning side and passes 1 within 60 steps at 2-5 m/s.
    for (strategy, straight) in [(StrategyChoice::Straight, true), (StrategyChoice::Curve, false)] {
        let mut cfg = ScenarioConfig::paper(4, 2);
        cfg.observation.evader_track = true;
        cfg.evader_strategy.kind = strategy;
        cfg.sensing.capture_radius = 1.0;
        // A 2 km field with everyone starting in its middle 200 m: nobody leaves in 60 steps.
        (cfg.field.width, cfg.field.height) = (2000.0, 2000.0);
        cfg.evaders.spawn_margin = 900.0;
        cfg.pursuers.spawn_margin = 900.0;
        let mut env = PursuitEnv::new(cfg).unwrap();
        assert_eq!(env.observation_dim(), 42);
        let mut obs = env.reset(11);
        let mut widest = 0.0f32;
        for _ in 0..60 {
            for o in &obs {
                assert_eq!(o.len(), 42);
                for &v in &o[38..42] {
                    if straight {
                        assert!(v.abs() < 1e-9, "{v}");
                    } else {
                        assert!(v.abs() <= 2.05, "{v}");
                    }
                }
                widest = widest.max(o[38].abs());
            }
            let step = env.step(&[COAST; 4]).unwrap();
            if step.terminated || step.truncated {
                break;
            }
            obs = step.observations;
        }
        if !straight {
            assert!(widest > 1.0, "widest offset {widest}");
        }
    }
}
