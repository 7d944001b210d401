//! The reachability bound (`capture_bound`) against what flies: no policy captures more than
//! the bound allows, a capture radius as large as the field makes every evader reachable, and
//! evaders whose paths depend on the pursuers are refused.

use pursuit_sim::{capture_bound, evaluate, Baseline, BoundError, EvalPlan, ScenarioConfig, StrategyChoice};

#[test]
fn the_scripted_policies_capture_no_more_than_the_bound() {
    for (n, m) in [(4, 2), (2, 2), (6, 3)] {
        let scenario = ScenarioConfig::paper(n, m);
        for strategy in [StrategyChoice::Straight, StrategyChoice::Curve] {
            let bound = capture_bound(&scenario, strategy, 150, 7).unwrap();
            assert_eq!(bound.evaders, 150 * m as u64);
            assert!(bound.turn_aware <= bound.bound, "{bound:?}");
            for baseline in [Baseline::Scripted, Baseline::ScriptedExitAware, Baseline::Planner] {
                let plan = EvalPlan::new(150, 7);
                let stats =
                    evaluate(&scenario, strategy, baseline.policy(7).as_mut(), plan, &mut ()).unwrap();
                assert!(
                    stats.capture_rate <= bound.bound,
                    "{n}v{m} {}: {} captures {} above the bound {}",
                    strategy.name(),
                    baseline.name(),
                    stats.capture_rate,
                    bound.bound
                );
            }
            // The bound leaves room: Table 1's evaders are faster, but not every one escapes.
            assert!(bound.bound > 0.0 && bound.bound < 1.0, "{bound:?}");
        }
    }
}

#[test]
fn a_capture_radius_as_large_as_the_field_reaches_every_evader() {
    let mut scenario = ScenarioConfig::paper(2, 2);
    scenario.sensing.capture_radius = 1000.0;
    let bound = capture_bound(&scenario, StrategyChoice::Curve, 20, 1).unwrap();
    assert_eq!((bound.bound, bound.turn_aware), (1.0, 1.0));
}

#[test]
fn evaders_that_react_to_the_pursuers_are_refused() {
    let scenario = ScenarioConfig::paper(4, 2);
    for strategy in [StrategyChoice::Intelligent, StrategyChoice::Mix] {
        let err = capture_bound(&scenario, strategy, 1, 0).unwrap_err();
        assert!(matches!(err, BoundError::Strategy(_)));
        assert!(err.to_string().contains(strategy.name()), "{err}");
    }
}
