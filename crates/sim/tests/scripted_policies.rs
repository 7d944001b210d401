//! The two scripted interceptors on hand-placed states: which evader each pursuer steers for.

use pursuit_sim::config::StrategyChoice;
use pursuit_sim::{
    EvaderStrategy, ExitAwareInterceptor, Policy, PursuitEnv, ScenarioConfig, ScriptedInterceptor, UavState,
};
use std::f64::consts::FRAC_PI_2;

fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
    UavState { x, y, v, heading }
}

fn placed(pursuers: &[UavState], evaders: &[UavState]) -> PursuitEnv {
    let mut cfg = ScenarioConfig::paper(pursuers.len(), evaders.len());
    cfg.evader_strategy.kind = StrategyChoice::Straight;
    let mut env = PursuitEnv::new(cfg).unwrap();
    env.set_states(pursuers, evaders, &vec![EvaderStrategy::Straight; evaders.len()])
        .unwrap();
    env
}

fn actions(policy: &mut dyn Policy, env: &PursuitEnv) -> Vec<f32> {
    let mut out = vec![0.0; 2 * env.pursuers().len()];
    policy.act(&env.view(), &[], &mut out);
    out
}

#[test]
fn exit_aware_chases_the_reachable_evader_that_leaves_first() {
    // p0 heads east between two slow evaders: e0 above it leaves the top edge in 100 s, e1
    // below it the bottom edge in 75 s. Both are within reach; e1 leaves first.
    let pursuers = [uav(250.0, 200.0, 2.5, 0.0), uav(50.0, 450.0, 2.5, 0.0)];
    let evaders = [
        uav(250.0, 300.0, 2.0, FRAC_PI_2),
        uav(250.0, 150.0, 2.0, -FRAC_PI_2),
    ];
    let env = placed(&pursuers, &evaders);
    let aware = actions(&mut ExitAwareInterceptor, &env);
    assert_eq!(aware[0], 1.0, "full speed");
    assert_eq!(aware[1], -1.0, "a full right turn, toward e1 below");
    // The allocated interceptor follows the allocation instead.
    let scripted = actions(&mut ScriptedInterceptor, &env);
    let own = env.allocation().target[0];
    assert_eq!(
        scripted[1],
        if own == 0 { 1.0 } else { -1.0 },
        "allocated to e{own}"
    );
    // p1 is 360 m from e1, which leaves in 75 s (188 m of flight at 2.5 m/s), so e1 is
    // too far for it: it steers for e0, which it can reach, whatever its allocation.
    let toward_e0 = actions(&mut ExitAwareInterceptor, &placed(&pursuers, &[evaders[0]; 2]));
    let toward_e1 = actions(&mut ExitAwareInterceptor, &placed(&pursuers, &[evaders[1]; 2]));
    assert_ne!(
        toward_e0[3], toward_e1[3],
        "the placement must tell the two apart"
    );
    assert_eq!(aware[3], toward_e0[3]);
}

#[test]
fn exit_aware_falls_back_to_the_allocation_when_nothing_is_reachable() {
    // Two fast evaders flying away from the pursuers toward the near edge: neither pursuer
    // reaches either before it leaves, so both interceptors give the same actions.
    let pursuers = [uav(100.0, 100.0, 2.0, 0.3), uav(150.0, 80.0, 1.5, -0.4)];
    let evaders = [uav(400.0, 200.0, 5.0, 0.0), uav(300.0, 450.0, 5.0, FRAC_PI_2)];
    let env = placed(&pursuers, &evaders);
    assert_eq!(
        actions(&mut ExitAwareInterceptor, &env),
        actions(&mut ScriptedInterceptor, &env)
    );
}

/// A scripted policy reads only a state view, so it drives a `VecEnv` as it drives single
/// environments: each env of the batch follows, step for step, a `PursuitEnv` that starts
/// from the same episode seed and flies the same policy on its own.
#[test]
fn scripted_policies_drive_a_vec_env_as_they_drive_single_envs() {
    use pursuit_sim::VecEnv;
    let cfg = ScenarioConfig::paper(4, 2);
    for policy in [
        &mut ScriptedInterceptor as &mut dyn Policy,
        &mut ExitAwareInterceptor,
    ] {
        let batch = 3;
        let mut vec = VecEnv::new(&cfg, batch, 11).unwrap();
        let mut singles: Vec<PursuitEnv> = (0..batch)
            .map(|b| {
                let mut env = PursuitEnv::new(cfg.clone()).unwrap();
                env.reset(vec.env(b).seed());
                env
            })
            .collect();
        let mut done = vec![false; batch];
        let mut actions = vec![0.0; batch * 4 * 2];
        let (mut obs, mut rewards, mut own) = (vec![0.0; 4 * 38], vec![0.0; 4], vec![0.0; 8]);
        let mut steps = 0;
        while !done.iter().all(|&d| d) {
            vec.act_with(policy, &mut actions).unwrap();
            vec.step(&actions).unwrap();
            steps += 1;
            for (b, env) in singles.iter_mut().enumerate() {
                if done[b] {
                    continue;
                }
                policy.act(&env.view(), &[], &mut own);
                assert_eq!(own, actions[b * 8..(b + 1) * 8], "env {b}, step {steps}: actions");
                let outcome = env.step_into(&own, &mut obs, &mut rewards).unwrap();
                assert_eq!(
                    rewards,
                    vec.rewards()[b * 4..(b + 1) * 4],
                    "env {b}, step {steps}"
                );
                done[b] = outcome.is_done();
                if done[b] {
                    assert_eq!(vec.outcomes()[b], outcome);
                }
            }
        }
        assert!(steps > 10, "episodes of more than a few steps were compared");
    }
    let mut vec = VecEnv::new(&cfg, 2, 0).unwrap();
    let err = vec.act_with(&mut ScriptedInterceptor, &mut [0.0; 3]).unwrap_err();
    assert!(err.to_string().contains("expected 16"), "{err}");
    vec.step(&[0.0; 16]).unwrap();
}
