//! The reachability bound (`capture_bound`) against what flies: no policy captures more than
//! the bound allows (on the presets, and on random scenarios whose evader paths are fixed by
//! their initial states, where it must hold episode by episode), a capture radius as large as
//! the field makes every evader reachable, and evaders whose paths depend on the pursuers are
//! refused.

use proptest::prelude::*;
use pursuit_sim::{capture_bound, evaluate, Baseline, BoundError, EvalPlan, ScenarioConfig, StrategyChoice};

#[test]
fn the_scripted_policies_capture_no_more_than_the_bound() {
    for (n, m) in [(4, 2), (2, 2), (6, 3)] {
        let scenario = ScenarioConfig::paper(n, m);
        for strategy in [StrategyChoice::Straight, StrategyChoice::Curve] {
            let bound = capture_bound(&scenario, strategy, 150, 7).unwrap();
            assert_eq!(bound.evaders, 150 * m as u64);
            assert!(bound.turn_aware_estimate <= bound.bound, "{bound:?}");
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
    assert_eq!((bound.bound, bound.turn_aware_estimate), (1.0, 1.0));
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Curving evaders, and straight ones at constant speed, fly a path fixed by their
    /// initial state, so in every episode the captures are at most the evaders the exit-aware
    /// bound counts, and so over any set of episodes.
    #[test]
    fn no_policy_captures_more_than_the_bound_on_random_scenarios(
        n in 1usize..6,
        extra in 0usize..3,
        side in 200.0f64..800.0,
        radius in 5.0f64..60.0,
        dt in 0.5f64..2.0,
        inward in any::<bool>(),
        curve in any::<bool>(),
        seed in 0u64..1000,
    ) {
        let m = (n.saturating_sub(extra)).max(1);
        let mut scenario = ScenarioConfig::paper(n, m);
        scenario.field.width = side;
        scenario.field.height = side * 0.8;
        scenario.sensing.capture_radius = radius;
        scenario.episode.dt = dt;
        scenario.episode.max_steps = 120;
        scenario.evaders.a_v_range = [0.0, 0.0];
        if inward {
            scenario.evaders.spawn_margin = side * 0.2;
            scenario.evaders.heading_spread_deg = 90.0;
        }
        let strategy = if curve { StrategyChoice::Curve } else { StrategyChoice::Straight };
        let bound = capture_bound(&scenario, strategy, 8, seed).unwrap();
        prop_assert!(bound.turn_aware_estimate <= bound.bound);
        for baseline in Baseline::ALL {
            let stats = evaluate(&scenario, strategy, baseline.policy(seed).as_mut(), EvalPlan::new(8, seed), &mut ())
                .unwrap();
            prop_assert!(
                stats.capture_rate <= bound.bound + 1e-12,
                "{} captures {} above the bound {:?}", baseline.name(), stats.capture_rate, bound
            );
        }
    }
}
