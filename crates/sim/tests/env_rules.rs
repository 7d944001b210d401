//! The rules of the game on hand-placed states: captures exactly at the radius, exits exactly
//! at the boundary, success, failure, truncation, frozen captured evaders, every reward term,
//! and refused actions.

use pursuit_sim::config::StrategyChoice;
use pursuit_sim::{AgentId, EvaderStrategy, Outcome, PursuitEnv, ScenarioConfig, SimError, UavState};
use std::f64::consts::PI;

/// n pursuers vs m straight evaders whose speed never changes (a_v range [0, 0]), so every
/// step is predictable by hand.
fn scenario(n: usize, m: usize) -> ScenarioConfig {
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
    let mut env = PursuitEnv::new(cfg);
    env.set_states(pursuers, evaders, &vec![EvaderStrategy::Straight; evaders.len()]);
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
    let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2));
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
    let env = PursuitEnv::new(ScenarioConfig::paper(4, 2));
    assert_eq!(env.agents(), vec!["p0", "p1", "p2", "p3"]);
    assert_eq!(env.observation_dim(), 25);
    assert_eq!(env.action_dim(), 2);
    assert_eq!(env.action_bounds(), (-1.0, 1.0));
    assert_eq!(pursuit_sim::observation::global_state_dim(4, 2), 100);
}
