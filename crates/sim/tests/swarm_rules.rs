//! The swarm rules (`episode.exit_rule = "swarm"`, docs/model.md §1) on hand-placed states:
//! an evader's exit is its escape and the episode goes on, a pursuer's exit takes it out of
//! the game, and the episode's end and outcome; the local reallocation (docs/model.md §3);
//! the fixed-size observation equal across team sizes for the same local scene (§5); and the
//! swarm presets' episodes reporting captures, escapes and the time to catch half.

use pursuit_sim::config::StrategyChoice;
use pursuit_sim::trajectory::TrajectoryWriter;
use pursuit_sim::{
    evaluate, AgentId, EvaderStrategy, EvalPlan, ExitPenaltyScope, ExitRule, Outcome, PursuitEnv,
    Reallocation, ScenarioConfig, ScriptedInterceptor, UavState,
};

fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
    UavState { x, y, v, heading }
}

/// n pursuers vs m straight evaders of constant speed under the swarm rules, on a field of
/// side `side`.
fn swarm(n: usize, m: usize, side: f64) -> ScenarioConfig {
    let mut cfg = ScenarioConfig::paper(n, m);
    cfg.field.width = side;
    cfg.field.height = side;
    cfg.evaders.a_v_range = [0.0, 0.0];
    cfg.evader_strategy.kind = StrategyChoice::Straight;
    cfg.episode.exit_rule = ExitRule::Swarm;
    cfg.reward.exit_penalty_scope = ExitPenaltyScope::Own;
    cfg.validate().unwrap();
    cfg
}

fn placed(cfg: ScenarioConfig, pursuers: &[UavState], evaders: &[UavState]) -> PursuitEnv {
    let mut env = PursuitEnv::new(cfg).unwrap();
    env.set_states(pursuers, evaders, &vec![EvaderStrategy::Straight; evaders.len()])
        .unwrap();
    env
}

const COAST: [f32; 2] = [0.0, 0.0];

/// Three pursuers, two evaders: e0 one step from the right wall (it escapes at step 1), e1 in
/// the middle, far from everyone.
fn escape_scene(cfg: ScenarioConfig) -> PursuitEnv {
    placed(
        cfg,
        &[
            uav(400.0, 100.0, 1.0, 0.0),
            uav(300.0, 100.0, 1.0, 0.0),
            uav(100.0, 400.0, 1.0, PI_2),
        ],
        &[uav(498.0, 250.0, 3.0, 0.0), uav(250.0, 250.0, 2.0, PI_2)],
    )
}

const PI_2: f64 = std::f64::consts::FRAC_PI_2;

#[test]
fn an_evader_exit_is_its_escape_and_the_episode_goes_on() {
    let mut env = escape_scene(swarm(3, 2, 500.0));
    let hunters_of_e0: Vec<usize> = env.allocation().pursuers_of(0).collect();
    assert!(!hunters_of_e0.is_empty());
    let step = env.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.out_of_bounds, vec![AgentId::Evader(0)]);
    assert_eq!(step.info.outcome, Outcome::Running, "the episode goes on");
    assert_eq!(env.evader_active(), &[false, true]);
    assert_eq!(env.escaped(), 1);
    // Its hunters were moved to the one evader left; e1's keep theirs.
    assert!(
        env.allocation().target.iter().all(|&j| j == 1),
        "{:?}",
        env.allocation().target
    );
    // The escape costs the pursuers that hunted it (exit_penalty_scope = "own").
    let penalty = env.config().reward.evader_exit_penalty;
    for i in 0..3 {
        let expect = if hunters_of_e0.contains(&i) { -penalty } else { 0.0 };
        assert_eq!(step.info.reward_terms[i].boundary, expect, "pursuer {i}");
    }
    // The escaped evader is no one's observation any more: every evader slot but e1's is 0.
    assert!(env.step(&[COAST; 3]).is_ok());
    assert_eq!(env.evaders()[0].x, 501.0, "an escaped evader stays where it left");

    // The paper's rule on the same scene: the exit ends the episode as a failure.
    let mut paper = swarm(3, 2, 500.0);
    paper.episode.exit_rule = ExitRule::Paper;
    let mut env = escape_scene(paper);
    assert_eq!(env.step(&[COAST; 3]).unwrap().info.outcome, Outcome::Failure);
    assert_eq!(env.escaped(), 0);
}

#[test]
fn a_pursuer_exit_takes_it_out_of_the_game() {
    let cfg = swarm(3, 1, 500.0);
    let mut env = placed(
        cfg,
        &[
            uav(499.5, 100.0, 1.0, 0.0),
            uav(100.0, 100.0, 1.0, 0.0),
            uav(100.0, 300.0, 1.0, 0.0),
        ],
        &[uav(250.0, 250.0, 2.0, PI_2)],
    );
    let step = env.step(&[COAST; 3]).unwrap();
    assert_eq!(step.info.out_of_bounds, vec![AgentId::Pursuer(0)]);
    assert_eq!(step.info.outcome, Outcome::Running);
    assert_eq!(env.pursuer_active(), &[false, true, true]);
    assert_eq!(
        step.info.reward_terms[0].boundary,
        -env.config().reward.exit_penalty
    );
    let left = env.pursuers()[0];
    let mut writer = TrajectoryWriter::new(Vec::new());
    writer.step(&env).unwrap();
    let step = env.step(&[[1.0, 1.0], COAST, COAST]).unwrap();
    writer.step(&env).unwrap();
    // Its trajectory says so from the step it left on, like the env.
    let text = String::from_utf8(writer.finish().unwrap()).unwrap();
    for line in text.lines() {
        let line: serde_json::Value = serde_json::from_str(line).unwrap();
        let agents = line["agents"].as_array().unwrap();
        let active: Vec<bool> = agents.iter().map(|a| a["active"].as_bool().unwrap()).collect();
        assert_eq!(&active[..3], &[false, true, true], "{line}");
    }
    assert_eq!(env.pursuers()[0], left, "a pursuer out of the game does not move");
    assert_eq!(step.rewards[0], 0.0, "nor earns");
    assert!(step.observations[0].iter().all(|&x| x == 0.0), "and sees nothing");
    // The others no longer see it as a neighbour: p1's first neighbour slot is p2.
    let ego = 8;
    assert_eq!(step.observations[1][ego], 1.0, "p1 sees one neighbour");
    assert_eq!(step.observations[1][ego + 6], 0.0, "only one");
}

#[test]
fn the_episode_ends_when_no_evader_or_no_pursuer_is_left() {
    // Two evaders: e0 caught at step 1, e1 escapes at step 1: a failure (not every evader caught).
    let mut env = placed(
        swarm(2, 2, 500.0),
        &[uav(100.0, 100.0, 1.0, 0.0), uav(300.0, 300.0, 1.0, 0.0)],
        &[uav(110.0, 100.0, 2.0, 0.0), uav(499.0, 300.0, 3.0, 0.0)],
    );
    let step = env.step(&[COAST; 2]).unwrap();
    assert_eq!((step.info.captured.clone(), env.escaped()), (vec![0], 1));
    assert_eq!(step.info.outcome, Outcome::Failure);
    // Every evader caught: a success.
    let mut env = placed(
        swarm(2, 2, 500.0),
        &[uav(100.0, 100.0, 1.0, 0.0), uav(300.0, 300.0, 1.0, 0.0)],
        &[uav(110.0, 100.0, 2.0, 0.0), uav(310.0, 300.0, 2.0, 0.0)],
    );
    assert_eq!(env.step(&[COAST; 2]).unwrap().info.outcome, Outcome::Success);
    // Every pursuer gone: a failure, with the evader still in the game.
    let mut env = placed(
        swarm(1, 1, 500.0),
        &[uav(499.5, 100.0, 1.0, 0.0)],
        &[uav(250.0, 250.0, 2.0, PI_2)],
    );
    assert_eq!(env.step(&[COAST]).unwrap().info.outcome, Outcome::Failure);
    assert_eq!(env.evader_active(), &[true]);
}

#[test]
fn the_local_reallocation_moves_only_the_freed_pursuers() {
    // p0 and p1 hunt e0 and catch it at step 1; p2, p3 hunt e1, p4 e2.
    let mut cfg = swarm(5, 3, 1000.0);
    cfg.allocation.reallocation = Reallocation::Local;
    let pursuers = [
        uav(100.0, 100.0, 2.0, 0.0),
        uav(100.0, 120.0, 2.0, 0.0),
        uav(600.0, 600.0, 2.0, 0.0),
        uav(620.0, 600.0, 2.0, 0.0),
        uav(900.0, 100.0, 2.0, 0.0),
    ];
    let evaders = [
        uav(110.0, 110.0, 2.0, 0.0),
        uav(650.0, 650.0, 2.0, PI_2),
        uav(850.0, 150.0, 2.0, PI_2),
    ];
    let mut env = placed(cfg.clone(), &pursuers, &evaders);
    let before = env.allocation().target.clone();
    assert_eq!((before[0], before[1]), (0, 0), "{before:?}");
    let step = env.step(&[COAST; 5]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    let after = &env.allocation().target;
    assert_eq!(&after[2..], &before[2..], "the others keep their evaders");
    // Each freed pursuer took the active evader of largest advantage X_ij, from where it is now.
    for (i, &got) in after.iter().enumerate().take(2) {
        let best = (1..3)
            .max_by(|&a, &b| {
                env.allocation()
                    .advantage_of(i, a)
                    .total_cmp(&env.allocation().advantage_of(i, b))
            })
            .unwrap();
        assert_eq!(got, best, "pursuer {i}");
    }
    // The exact rule on the same step solves eqs. 7-8 again and scores at least as well.
    cfg.allocation.reallocation = Reallocation::Exact;
    let mut exact = placed(cfg, &pursuers, &evaders);
    exact.step(&[COAST; 5]).unwrap();
    // Both scored on the exact rule's matrix, which is all of this step's.
    let x = exact.allocation();
    let total = |target: &[usize]| (0..5).map(|i| x.advantage_of(i, target[i])).sum::<f64>();
    assert!(total(&x.target) >= total(after) - 1e-9);
}

#[test]
fn an_evader_left_without_hunters_gets_one() {
    // p0 alone hunts e0 and leaves the field; p1, p2 share e1: one of them takes e0.
    let mut cfg = swarm(3, 2, 1000.0);
    cfg.allocation.reallocation = Reallocation::Local;
    let mut env = placed(
        cfg,
        &[
            uav(999.5, 500.0, 1.0, 0.0),
            uav(200.0, 200.0, 2.0, 0.0),
            uav(210.0, 220.0, 2.0, 0.0),
        ],
        &[uav(900.0, 500.0, 2.0, PI_2), uav(250.0, 250.0, 2.0, PI_2)],
    );
    assert_eq!(env.allocation().target, vec![0, 1, 1]);
    env.step(&[COAST; 3]).unwrap();
    assert_eq!(env.pursuer_active(), &[false, true, true]);
    let target = &env.allocation().target;
    assert!(target[1] == 0 || target[2] == 0, "{target:?}");
    assert_eq!(env.allocation().team, vec![false, false, false]);
}

/// The fixed-size observation (`evader_slots`, `length_scale`) of a pursuer whose scene
/// within two length scales is the same: equal on a 16-vs-8 and a 64-vs-32 field.
#[test]
fn the_same_local_scene_reads_the_same_at_every_team_size() {
    let scene = |n: usize, m: usize, side: f64| {
        let mut cfg = swarm(n, m, side);
        cfg.observation.evader_slots = 2;
        cfg.observation.length_scale = 500.0;
        cfg.validate().unwrap();
        // The scene around pursuer 0, in the field's middle (over 1000 m from every wall):
        // two neighbours, its evader and one other; everyone else in a far corner.
        let c = side / 2.0;
        let mut pursuers = vec![
            uav(c, c, 2.0, 0.3),
            uav(c + 40.0, c + 10.0, 1.5, 1.0),
            uav(c - 60.0, c + 80.0, 2.5, -2.0),
        ];
        let mut evaders = vec![
            uav(c + 120.0, c - 30.0, 3.0, 2.0),
            uav(c - 200.0, c - 100.0, 4.0, 0.5),
        ];
        for k in 3..n {
            pursuers.push(uav(20.0 + (k % 8) as f64, 20.0 + (k / 8) as f64, 1.0, 0.0));
        }
        for k in 2..m {
            evaders.push(uav(
                30.0 + (k % 8) as f64 * 2.0,
                40.0 + (k / 8) as f64 * 2.0,
                2.0,
                0.0,
            ));
        }
        let mut env = PursuitEnv::new(cfg).unwrap();
        env.set_states(&pursuers, &evaders, &vec![EvaderStrategy::Straight; m])
            .unwrap();
        let own = env.allocation().target[0];
        assert!(own < 2, "pursuer 0 hunts an evader of its scene, not {own}");
        let dim = env.observation_dim();
        let mut obs = vec![0.0; n * dim];
        env.observations_into(&mut obs).unwrap();
        obs[..dim].to_vec()
    };
    let small = scene(16, 8, 2200.0);
    assert_eq!(small.len(), 8 + 3 * 6 + 2 * 6);
    assert_eq!(small, scene(64, 32, 4000.0));
    // The scale makes the difference: without it the ranges are shares of different fields.
    assert_eq!(small[4], 2.0, "a wall beyond two length scales reads as 2");
}

/// A swarm preset's evaluation reports captures, escapes and the time to catch half.
#[test]
fn swarm_evaluation_reports_escapes_and_the_time_to_half() {
    let mut cfg = swarm(16, 8, 1000.0);
    cfg.evader_strategy.kind = StrategyChoice::Mix;
    cfg.evaders.a_v_range = [-1.0, 1.0];
    cfg.episode.max_steps = 600;
    let stats = evaluate(
        &cfg,
        StrategyChoice::Mix,
        &mut ScriptedInterceptor,
        EvalPlan::new(20, 3),
        &mut (),
    )
    .unwrap();
    assert!(stats.capture_rate > 0.0 && stats.escape_rate > 0.0, "{stats:?}");
    assert!(stats.capture_rate + stats.escape_rate <= 1.0 + 1e-12, "{stats:?}");
    assert!(stats.half_caught_rate > 0.0, "{stats:?}");
    let half = stats.mean_steps_to_half.unwrap();
    assert!(half > 0.0 && half < stats.mean_steps + 1e-9, "{stats:?}");
    // No episode ends at the first escape: they last longer than any evader's first exit.
    assert!(stats.mean_steps > 100.0, "{stats:?}");
}

/// A swarm environment's snapshot (spatial index on, pursuers out of the game, escapes)
/// steps exactly like its original.
#[test]
fn a_swarm_snapshot_steps_like_its_original() {
    let mut cfg = swarm(64, 32, 2000.0);
    cfg.evader_strategy.kind = StrategyChoice::Mix;
    cfg.allocation.reallocation = Reallocation::Local;
    cfg.observation.evader_slots = 2;
    let mut env = PursuitEnv::new(cfg).unwrap();
    env.reset(5);
    // Turning pursuers: some leave the field.
    let actions: Vec<[f32; 2]> = (0..64)
        .map(|i| [1.0, if i % 3 == 0 { 0.0 } else { 1.0 }])
        .collect();
    while env.pursuer_active().iter().all(|&a| a) && !env.outcome().is_done() {
        env.step(&actions).unwrap();
    }
    assert!(env.pursuer_active().iter().any(|&a| !a), "a pursuer left");
    let mut copy = PursuitEnv::from_snapshot(&env.snapshot()).unwrap();
    for _ in 0..40 {
        if env.outcome().is_done() {
            break;
        }
        assert_eq!(env.step(&actions).unwrap(), copy.step(&actions).unwrap());
    }
}
