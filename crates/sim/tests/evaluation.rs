//! The toolkit's one evaluation (`evaluate`, `evaluate_parallel`): its statistics against an
//! independent replay of the same episodes step by step, the parallel path against the
//! sequential one, and clear refusals of bad plans and bad actions.

use pursuit_sim::{
    episode_seed, evaluate, evaluate_parallel, Baseline, EvalError, EvalPlan, Outcome, Policy, PursuitEnv,
    ScenarioConfig, ScriptedInterceptor, StateView, StrategyChoice,
};

/// The same episodes played by hand: reset to `episode_seed(seed, k)`, step until done,
/// summing every pursuer's reward terms per step.
fn by_hand(scenario: &ScenarioConfig, strategy: StrategyChoice, plan: EvalPlan) -> [f64; 7] {
    let mut scenario = scenario.clone();
    scenario.evader_strategy.kind = strategy;
    let mut env = PursuitEnv::new(scenario).unwrap();
    let mut policy = ScriptedInterceptor;
    let n = env.n();
    let mut obs = vec![0.0; n * env.observation_dim()];
    let mut next = obs.clone();
    let mut rewards = vec![0.0; n];
    let mut actions = vec![0.0; 2 * n];
    let (mut captures, mut successes, mut failures, mut steps) = (0usize, 0usize, 0usize, 0usize);
    let (mut ret, mut discounted) = (0.0, 0.0);
    for k in 0..plan.episodes {
        env.reset_into(episode_seed(plan.seed, k), &mut obs).unwrap();
        let mut t = 0;
        loop {
            policy.act(&env.view(), &obs, &mut actions);
            let outcome = env.step_into(&actions, &mut next, &mut rewards).unwrap();
            let r: f64 = env.reward_terms().iter().map(|t| t.total()).sum();
            ret += r;
            discounted += plan.gamma.powi(t) * r;
            captures += env.captured_now().len();
            t += 1;
            std::mem::swap(&mut obs, &mut next);
            if outcome.is_done() {
                successes += (outcome == Outcome::Success) as usize;
                failures += (outcome == Outcome::Failure) as usize;
                steps += t as usize;
                break;
            }
        }
    }
    let k = plan.episodes as f64;
    [
        captures as f64 / (k * env.m() as f64),
        successes as f64 / k,
        failures as f64 / k,
        steps as f64 / k,
        ret / k,
        discounted / k,
        plan.gamma,
    ]
}

#[test]
fn statistics_match_the_episodes_replayed_by_hand() {
    let scenario = ScenarioConfig::paper(4, 2);
    for (strategy, gamma) in [(StrategyChoice::Straight, 0.98), (StrategyChoice::Mix, 0.9)] {
        let plan = EvalPlan::new(12, 5).with_gamma(gamma);
        let s = evaluate(&scenario, strategy, &mut ScriptedInterceptor, plan, &mut ()).unwrap();
        let got = [
            s.capture_rate,
            s.success_rate,
            s.failure_rate,
            s.mean_steps,
            s.mean_return,
            s.mean_discounted_return,
            s.gamma,
        ];
        let want = by_hand(&scenario, strategy, plan);
        for (name, (g, w)) in [
            "capture",
            "success",
            "failure",
            "steps",
            "return",
            "discounted",
            "gamma",
        ]
        .iter()
        .zip(got.iter().zip(want))
        {
            assert!(
                (g - w).abs() <= 1e-9 * w.abs().max(1.0),
                "{name}: {g} against {w} by hand"
            );
        }
        assert_eq!(s.episodes, 12);
        assert_eq!(s.strategy, strategy);
        // A discount below 1 weighs later (mostly negative or small) rewards less: the two
        // returns differ unless every episode is one step long.
        assert_ne!(s.mean_return, s.mean_discounted_return);
    }
}

#[test]
fn the_parallel_evaluation_gives_the_sequential_numbers() {
    let scenario = ScenarioConfig::paper(4, 2);
    let plan = EvalPlan::new(24, 3);
    for baseline in [Baseline::Scripted, Baseline::ScriptedExitAware] {
        let one = evaluate(
            &scenario,
            StrategyChoice::Mix,
            baseline.policy(0).as_mut(),
            plan,
            &mut (),
        )
        .unwrap();
        let many = evaluate_parallel(&scenario, StrategyChoice::Mix, || baseline.policy(0), plan).unwrap();
        assert_eq!(one, many, "{}", baseline.name());
    }
}

#[test]
fn every_baseline_is_found_by_its_name() {
    for b in Baseline::ALL {
        assert_eq!(Baseline::parse(b.name()), Some(b));
    }
    assert_eq!(Baseline::parse("clever"), None);
}

#[test]
fn a_discount_outside_zero_to_one_is_refused_by_value() {
    let scenario = ScenarioConfig::paper(2, 2);
    for gamma in [0.0, 1.5, f64::NAN] {
        let plan = EvalPlan::new(1, 0).with_gamma(gamma);
        let err = evaluate(
            &scenario,
            StrategyChoice::Mix,
            &mut ScriptedInterceptor,
            plan,
            &mut (),
        )
        .unwrap_err();
        assert!(matches!(err, EvalError::Plan(_)), "{err}");
        assert!(err.to_string().contains(&format!("gamma = {gamma}")), "{err}");
    }
}

/// Flies NaN for pursuer 1's turn command.
struct Broken;

impl Policy for Broken {
    fn act(&mut self, _state: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
        actions.fill(0.0);
        actions[3] = f32::NAN;
    }
}

#[test]
fn a_policy_that_flies_nan_stops_the_evaluation_with_the_env_s_error() {
    let scenario = ScenarioConfig::paper(2, 2);
    let err = evaluate(
        &scenario,
        StrategyChoice::Mix,
        &mut Broken,
        EvalPlan::new(3, 0),
        &mut (),
    )
    .unwrap_err();
    let EvalError::Sim(sim) = &err else {
        panic!("expected the env's refusal, got {err}");
    };
    let text = sim.to_string();
    assert!(
        text.contains("a_alpha") && text.contains("p1") && text.contains("NaN"),
        "{text}"
    );
}

/// The per-episode captures are the episodes' own, in order: an evaluation of the first k
/// episodes captures their sum, and together they give the capture rate.
#[test]
fn the_per_episode_captures_are_each_episode_s_own() {
    let scenario = ScenarioConfig::paper(4, 2);
    let run = |episodes: u64| {
        let plan = EvalPlan::new(episodes, 9);
        evaluate(
            &scenario,
            StrategyChoice::Mix,
            Baseline::Scripted.policy(0).as_mut(),
            plan,
            &mut (),
        )
        .unwrap()
    };
    let stats = run(12);
    let captures = stats.episode_captures.clone().expect("the evaluation keeps them");
    assert_eq!((captures.len(), stats.evaders), (12, 2));
    let total: u32 = captures.iter().sum();
    assert!((stats.capture_rate - total as f64 / 24.0).abs() < 1e-12);
    assert!(
        captures.iter().any(|&c| c != captures[0]),
        "a case whose episodes differ: {captures:?}"
    );
    for k in [1usize, 5, 11] {
        let prefix = run(k as u64);
        assert_eq!(prefix.episode_captures.as_deref(), Some(&captures[..k]));
    }
    assert!(stats.summary().episode_captures.is_none());
}
