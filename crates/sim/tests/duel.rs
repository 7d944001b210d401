//! The two-sided game's rules on hand-placed states (docs/model.md §9): learned evaders move by
//! the actions given, an evader that leaves the field is out and the episode goes on, the
//! evaders' reward terms by hand, a pursuer's exit still fails the mission, the step limit is
//! the evaders' win; and the refusals that keep the two modes apart.

use pursuit_sim::config::SidePolicy;
use pursuit_sim::{AgentId, EvaderStrategy, Outcome, PursuitEnv, ScenarioConfig, SimError, UavState};

fn duel(n: usize, m: usize) -> ScenarioConfig {
    let mut cfg = ScenarioConfig::paper(n, m);
    cfg.evaders.policy = Some(SidePolicy::Learned);
    cfg.validate().unwrap();
    cfg
}

fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
    UavState { x, y, v, heading }
}

/// An env of `cfg` with the given states (the strategies are unused by learned evaders).
fn placed(cfg: ScenarioConfig, pursuers: &[UavState], evaders: &[UavState]) -> PursuitEnv {
    let mut env = PursuitEnv::new(cfg).unwrap();
    env.reset(1);
    let strategies = vec![EvaderStrategy::Straight; evaders.len()];
    env.set_states(pursuers, evaders, &strategies).unwrap();
    env
}

#[test]
fn learned_evaders_need_their_actions_and_scripted_ones_refuse_them() {
    let mut env = PursuitEnv::new(duel(2, 1)).unwrap();
    env.reset(3);
    let err = env.step(&[[0.0, 0.0]; 2]).unwrap_err();
    assert_eq!(err, SimError::EvaderActionsMissing);
    assert!(err.to_string().contains("set_evader_actions"), "{err}");
    let err = env.set_evader_actions(&[0.0, f32::NAN]).unwrap_err().to_string();
    assert!(
        err.contains("a_alpha of evader e0") && err.contains("NaN"),
        "{err}"
    );
    let err = env.set_evader_actions(&[0.0; 4]).unwrap_err().to_string();
    assert!(err.contains("expected 2"), "{err}");
    env.set_evader_actions(&[0.0, 0.0]).unwrap();
    env.step(&[[0.0, 0.0]; 2]).unwrap();
    // Each step needs its own evader actions.
    assert_eq!(
        env.step(&[[0.0, 0.0]; 2]).unwrap_err(),
        SimError::EvaderActionsMissing
    );

    // step_duel_into checks both sides before it touches anything.
    let (mut obs, mut rewards) = (vec![0.0; 2 * env.observation_dim()], vec![0.0; 2]);
    let before = env.snapshot();
    let err = env.step_duel_into(
        &[0.0, 0.0, f32::INFINITY, 0.0],
        &[0.0, 0.0],
        &mut obs,
        &mut rewards,
    );
    assert!(err.unwrap_err().to_string().contains("a_v of pursuer p1"));
    assert_eq!(env.snapshot(), before, "a refused step changes nothing");
    assert_eq!(
        env.step(&[[0.0, 0.0]; 2]).unwrap_err(),
        SimError::EvaderActionsMissing
    );
    env.step_duel_into(&[0.0; 4], &[0.5, 0.0], &mut obs, &mut rewards)
        .unwrap();
    assert_eq!(env.t(), 2);

    let mut scripted = PursuitEnv::new(ScenarioConfig::paper(2, 1)).unwrap();
    scripted.reset(3);
    assert_eq!(
        scripted.set_evader_actions(&[0.0, 0.0]).unwrap_err(),
        SimError::EvadersNotLearned
    );
}

#[test]
fn the_actions_drive_the_evaders_by_eq2() {
    // Full throttle and full left turn: v' = 3 + 1, heading' = pi/6, then the move of eq. 2.
    let mut env = placed(
        duel(2, 1),
        &[uav(10.0, 10.0, 1.0, 0.0), uav(20.0, 10.0, 1.0, 0.0)],
        &[uav(250.0, 250.0, 3.0, 0.0)],
    );
    env.set_evader_actions(&[1.0, 1.0]).unwrap();
    env.step(&[[0.0, 0.0]; 2]).unwrap();
    let e = env.evaders()[0];
    let heading = std::f64::consts::PI / 6.0;
    assert!((e.v - 4.0).abs() < 1e-12);
    assert!((e.heading - heading).abs() < 1e-12);
    assert!((e.x - (250.0 + 4.0 * heading.cos())).abs() < 1e-9);
    assert!((e.y - (250.0 + 4.0 * heading.sin())).abs() < 1e-9);
}

#[test]
fn an_exit_is_a_catch_and_the_game_goes_on() {
    let cfg = duel(2, 2);
    let duel_cfg = cfg.duel.clone();
    // Evader 0 is 1 m from the east wall flying east at 5 m/s; evader 1 is far from everyone.
    let pursuers = [uav(100.0, 100.0, 1.0, 0.0), uav(100.0, 400.0, 1.0, 0.0)];
    let evaders = [
        uav(499.0, 250.0, 5.0, 0.0),
        uav(300.0, 250.0, 2.0, std::f64::consts::FRAC_PI_2),
    ];
    let mut env = placed(cfg, &pursuers, &evaders);
    env.set_evader_actions(&[0.0; 4]).unwrap();
    let step = env.step(&[[0.0, 0.0]; 2]).unwrap();
    assert_eq!(env.exited_now(), &[0]);
    assert!(
        step.info.out_of_bounds.is_empty(),
        "an evader's exit is no mission failure"
    );
    assert_eq!(step.info.outcome, Outcome::Running);
    assert_eq!(env.evader_active(), &[false, true]);
    let terms = env.evader_reward_terms();
    assert_eq!(terms[0].exit, -duel_cfg.exit_penalty);
    assert_eq!((terms[0].survive, terms[0].capture), (0.0, 0.0));
    assert_eq!(terms[1].survive, duel_cfg.survive_reward);
    // The pursuers pay no evader-exit penalty for it.
    assert!(step.info.reward_terms.iter().all(|t| t.boundary == 0.0));

    // Evader 1's distance term by hand: pursuers fly east at 1 m/s, it flies north at 2 m/s.
    let e = env.evaders()[1];
    let nearest = |e: &UavState, ps: &[UavState]| {
        ps.iter()
            .map(|p| ((p.x - e.x).powi(2) + (p.y - e.y).powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min)
    };
    let before = nearest(&e, env.pursuers());
    env.set_evader_actions(&[0.0; 4]).unwrap();
    env.step(&[[0.0, 0.0]; 2]).unwrap();
    let after = nearest(&env.evaders()[1], env.pursuers());
    let terms = env.evader_reward_terms();
    assert!((terms[1].distance - duel_cfg.distance_weight * (after - before)).abs() < 1e-9);
    assert_eq!(
        terms[0],
        pursuit_sim::EvaderRewardTerms::default(),
        "an evader out of the game earns nothing"
    );

    // The last evader captured: success, with the capture penalty.
    let pursuers = [uav(290.0, 250.0, 1.0, 0.0), uav(100.0, 400.0, 1.0, 0.0)];
    let mut env = placed(duel(2, 1), &pursuers, &[uav(300.0, 250.0, 2.0, 0.0)]);
    env.set_evader_actions(&[0.0; 2]).unwrap();
    let step = env.step(&[[0.0, 0.0]; 2]).unwrap();
    assert_eq!(step.info.captured, vec![0]);
    assert_eq!(step.info.outcome, Outcome::Success);
    assert_eq!(env.evader_reward_terms()[0].capture, -duel_cfg.capture_penalty);
}

#[test]
fn a_pursuer_exit_fails_and_the_step_limit_is_the_evaders_win() {
    let mut env = placed(
        duel(2, 1),
        &[uav(499.5, 100.0, 2.0, 0.0), uav(100.0, 100.0, 1.0, 0.0)],
        &[uav(250.0, 400.0, 2.0, 0.0)],
    );
    env.set_evader_actions(&[0.0; 2]).unwrap();
    let step = env.step(&[[0.0, 0.0]; 2]).unwrap();
    assert_eq!(step.info.out_of_bounds, vec![AgentId::Pursuer(0)]);
    assert_eq!(step.info.outcome, Outcome::Failure);

    let mut cfg = duel(2, 1);
    cfg.episode.max_steps = 3;
    // The evader circles at the field's centre, far from pursuers that stand still.
    let mut env = placed(
        cfg.clone(),
        &[uav(20.0, 20.0, 1.0, 0.0), uav(30.0, 20.0, 1.0, 0.0)],
        &[uav(250.0, 250.0, 2.0, 0.0)],
    );
    let mut survived = 0.0;
    for t in 1..=3 {
        env.set_evader_actions(&[-1.0, 1.0]).unwrap();
        let step = env.step(&[[-1.0, 0.0]; 2]).unwrap();
        survived += env.evader_reward_terms()[0].survive;
        assert_eq!(step.truncated, t == 3);
    }
    assert_eq!(env.outcome(), Outcome::Truncated);
    assert!((survived - 3.0 * cfg.duel.survive_reward).abs() < 1e-12);
}

#[test]
fn the_evader_observations_follow_the_state() {
    let mut env = PursuitEnv::new(duel(3, 2)).unwrap();
    env.reset(9);
    let dim = env.evader_observation_dim();
    assert_eq!(dim, 5 + 5 * 3 + 3);
    let mut obs = vec![0.0; 2 * dim];
    env.evader_observations_into(&mut obs).unwrap();
    let e = env.evaders()[1];
    assert!((obs[dim] as f64 - e.x / 500.0).abs() < 1e-6);
    assert!((obs[dim + 1] as f64 - e.y / 500.0).abs() < 1e-6);
    assert!(obs.iter().all(|x| x.is_finite()));
    assert!(env.evader_observations_into(&mut obs[1..]).is_err());
}

#[test]
fn the_presets_stay_as_they_were() {
    // No `policy` key and no [duel] section in a scripted scenario's resolved TOML, so every
    // existing preset and run folder reads as before; a learned one writes both when set.
    let text = ScenarioConfig::paper(4, 2).to_toml_string();
    assert!(!text.contains("policy") && !text.contains("[duel]"), "{text}");
    let mut cfg = duel(4, 2);
    cfg.duel.survive_reward = 0.3;
    let text = cfg.to_toml_string();
    assert!(
        text.contains("policy = \"learned\"") && text.contains("[duel]"),
        "{text}"
    );
    assert_eq!(ScenarioConfig::from_toml_str(&text).unwrap(), cfg);

    let err = ScenarioConfig::from_toml_str("[pursuers]\ncount = 2\npolicy = \"learned\"\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("pursuers.policy"), "{err}");
    let err = ScenarioConfig::from_toml_str("[evaders]\npolicy = \"smart\"\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("smart"), "{err}");
    let err = ScenarioConfig::from_toml_str("[duel]\nsurvive_reward = inf\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("duel.survive_reward"), "{err}");
}

#[test]
fn a_vec_env_of_the_duel_has_a_row_per_agent() {
    use pursuit_sim::VecEnv;
    let cfg = duel(4, 2);
    let mut v = VecEnv::new(&cfg, 3, 5).unwrap();
    let (od, ed) = (cfg.observation_dim(), pursuit_sim::evader_observation_dim(4, 2));
    let width = od.max(ed);
    assert_eq!((v.n(), v.pursuers(), v.observation_dim()), (6, 4, width));
    assert!(v.learned_evaders());
    let mut actions = vec![0.0f32; 3 * 6 * 2];
    for (k, a) in actions.iter_mut().enumerate() {
        *a = ((k * 37 % 17) as f32 / 8.0) - 1.0;
    }
    let mut ended = 0;
    for _ in 0..120 {
        v.step(&actions).unwrap();
        for b in 0..3 {
            let (rows, rewards) = (
                &v.observations()[b * 6 * width..(b + 1) * 6 * width],
                &v.rewards()[b * 6..(b + 1) * 6],
            );
            if v.terminated()[b] || v.truncated()[b] {
                ended += 1;
                continue;
            }
            // The joint rows are each side's own observation, zero-padded, and each agent's reward.
            let env = v.env(b);
            let mut p = vec![0.0; 4 * od];
            env.observations_into(&mut p).unwrap();
            let mut e = vec![0.0; 2 * ed];
            env.evader_observations_into(&mut e).unwrap();
            for i in 0..4 {
                assert_eq!(&rows[i * width..i * width + od], &p[i * od..(i + 1) * od]);
                assert!(rows[i * width + od..(i + 1) * width].iter().all(|&x| x == 0.0));
                assert_eq!(rewards[i], env.reward_terms()[i].total() as f32);
            }
            for j in 0..2 {
                let row = &rows[(4 + j) * width..(5 + j) * width];
                assert_eq!(&row[..ed], &e[j * ed..(j + 1) * ed]);
                assert!(row[ed..].iter().all(|&x| x == 0.0));
                assert_eq!(rewards[4 + j], env.evader_reward_terms()[j].total() as f32);
            }
        }
    }
    assert!(ended > 0, "some episodes ended and were reset");
    // A NaN in an evader's action is refused with its slot and name, before anything moves.
    actions[2 * 6 * 2 + 2 * 5 + 1] = f32::NAN;
    let err = v.step(&actions).unwrap_err().to_string();
    assert!(err.contains("evader e1 in env 2"), "{err}");
    let short = vec![0.0f32; 3 * 4 * 2];
    assert!(v.step(&short).unwrap_err().to_string().contains("expected 36"));
    // Scripted policies fly one-sided batches only.
    let mut policy = pursuit_sim::ScriptedInterceptor;
    assert!(v.act_with(&mut policy, &mut [0.0; 36]).is_err());
    // A copy steps like its original.
    actions.fill(0.25);
    let mut copy = VecEnv::from_snapshot(&v.snapshot()).unwrap();
    v.step(&actions).unwrap();
    copy.step(&actions).unwrap();
    assert_eq!(
        (v.observations(), v.rewards(), v.exits()),
        (copy.observations(), copy.rewards(), copy.exits())
    );
}

#[test]
fn the_duel_evaluation_counts_both_ways_out() {
    use pursuit_sim::{evaluate_duel, EvalPlan, JointPolicy, StateView};
    /// Pursuers brake and hold their heading; evaders fly straight at full throttle, so
    /// most of them meet the wall.
    struct Straight;
    impl JointPolicy for Straight {
        fn act(&mut self, view: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
            let n = view.pursuers().len();
            for (k, a) in actions.chunks_exact_mut(2).enumerate() {
                a.copy_from_slice(if k < n { &[-1.0, 0.0] } else { &[1.0, 0.0] });
            }
        }
    }
    // Only the penalties count: each evader's return is -20 per capture or exit, so the mean
    // return per evader is -20 times the caught rate.
    let mut cfg = duel(4, 2);
    cfg.duel.survive_reward = 0.0;
    cfg.duel.distance_weight = 0.0;
    // Without the wall shield (with it, no evader flying straight leaves: exit_rate 0).
    cfg.duel.wall_margin = 0.0;
    let stats = evaluate_duel(&cfg, &mut Straight, EvalPlan::new(60, 3)).unwrap();
    assert_eq!(stats.episodes, 60);
    assert!((stats.caught_rate - stats.capture_rate - stats.exit_rate).abs() < 1e-12);
    assert!(stats.exit_rate > 0.3, "{stats:?}");
    assert!(
        stats.exit_episode_rate >= stats.exit_rate && stats.exit_episode_rate <= 2.0 * stats.exit_rate,
        "{stats:?}"
    );
    assert!((stats.success_rate + stats.failure_rate + stats.truncated_rate - 1.0).abs() < 1e-12);
    assert!(
        (stats.evader_mean_return + 20.0 * stats.caught_rate).abs() < 1e-9,
        "{stats:?}"
    );
    // The same plan, the same numbers.
    assert_eq!(
        evaluate_duel(&cfg, &mut Straight, EvalPlan::new(60, 3)).unwrap(),
        stats
    );
    let err = evaluate_duel(&ScenarioConfig::paper(4, 2), &mut Straight, EvalPlan::new(1, 0)).unwrap_err();
    assert!(err.to_string().contains("evaders.policy"), "{err}");
}

#[test]
fn the_wall_shield_never_lets_an_evader_turn_towards_a_near_wall() {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_6, PI};
    let pursuers = [uav(400.0, 400.0, 1.0, 0.0), uav(400.0, 100.0, 1.0, 0.0)];
    let step = |start: UavState, request: [f32; 2]| {
        let mut env = placed(duel(2, 1), &pursuers, &[start]);
        env.set_evader_actions(&request).unwrap();
        env.step(&[[0.0, 0.0]; 2]).unwrap();
        env.evaders()[0]
    };
    // 20 m from the left wall, flying at it and asking for a right turn (still outward):
    // the full turn towards the centre (bearing 0, +pi from the heading: a left turn), and,
    // flying out already, the full deceleration.
    let e = step(uav(20.0, 250.0, 4.0, PI), [1.0, -1.0]);
    assert!((e.v - 3.0).abs() < 1e-12, "{e:?}");
    assert!((e.heading - (PI + FRAC_PI_6 - 2.0 * PI)).abs() < 1e-12, "{e:?}");
    // Flying along the wall (+y, the centre on its right) and asking to turn left, towards
    // the wall: turned right instead.
    let e = step(uav(20.0, 250.0, 4.0, FRAC_PI_2), [0.0, 1.0]);
    assert!((e.heading - FRAC_PI_3).abs() < 1e-12, "{e:?}");
    assert!((e.v - 4.0).abs() < 1e-12, "{e:?}");
    // Flying inward, or beyond the margin: the request stands.
    for start in [uav(20.0, 250.0, 4.0, 0.0), uav(45.0, 250.0, 4.0, PI)] {
        let e = step(start, [1.0, -1.0]);
        assert!((e.v - 5.0).abs() < 1e-12, "{start:?} -> {e:?}");
        assert!(
            (e.heading - (start.heading - FRAC_PI_6)).abs() < 1e-12,
            "{start:?} -> {e:?}"
        );
    }
    // Off (wall_margin = 0), the evader flies out as asked.
    let mut cfg = duel(2, 1);
    cfg.duel.wall_margin = 0.0;
    let mut env = placed(cfg, &pursuers, &[uav(3.0, 250.0, 4.0, PI)]);
    env.set_evader_actions(&[1.0, 0.0]).unwrap();
    env.step(&[[0.0, 0.0]; 2]).unwrap();
    assert_eq!(env.exited_now(), &[0]);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(1024))]

    /// With the shield, an evader that starts 25 m or more inside the field never leaves it,
    /// whatever its heading, its speed and the actions it is given (docs/model.md §9's bound:
    /// a right-angle turn at top speed moves it at most about 15 m towards a wall).
    #[test]
    fn a_shielded_evader_never_leaves_the_field(
        x in 25.0f64..475.0,
        y in 25.0f64..475.0,
        v in 2.0f64..5.0,
        heading in -3.2f64..3.2,
        actions in proptest::collection::vec((-1.0f32..1.0, -1.0f32..1.0), 300),
    ) {
        // Two pursuers parked in a corner (no minimum speed here, a 1 m capture radius): only
        // the evader's motion is under test.
        let pursuers = [uav(250.0, 1.0, 0.0, 0.0), uav(251.0, 1.0, 0.0, 0.0)];
        let mut cfg = duel(2, 1);
        cfg.pursuers.speed_range = [0.0, 2.5];
        cfg.sensing.capture_radius = 1.0;
        cfg.episode.max_steps = 300;
        let mut env = placed(cfg, &pursuers, &[uav(x, y, v, heading)]);
        for (u_v, u_alpha) in actions {
            env.set_evader_actions(&[u_v, u_alpha]).unwrap();
            let step = env.step(&[[-1.0, 0.0]; 2]).unwrap();
            proptest::prop_assert!(env.exited_now().is_empty(), "{:?}", env.evaders()[0]);
            let e = env.evaders()[0];
            proptest::prop_assert!((0.0..=500.0).contains(&e.x) && (0.0..=500.0).contains(&e.y), "{:?}", e);
            if step.terminated || step.truncated {
                break;
            }
        }
    }
}
