//! The searching planner against the planner it searches from: on the same episodes, against
//! the manoeuvres the planner's straight-line guess gets wrong, it catches more.

use pursuit_sim::{evaluate, Baseline, EvalPlan, ScenarioConfig, StrategyChoice};

fn capture(scenario: &ScenarioConfig, baseline: Baseline, strategy: StrategyChoice) -> f64 {
    let plan = EvalPlan::new(120, 13);
    evaluate(scenario, strategy, baseline.policy(13).as_mut(), plan, &mut ())
        .unwrap()
        .capture_rate
}

#[test]
fn the_search_catches_more_curving_and_reacting_evaders_than_the_planner() {
    for (name, scenario) in [
        ("4v2", ScenarioConfig::paper(4, 2)),
        ("2v2", ScenarioConfig::paper(2, 2)),
    ] {
        for strategy in [StrategyChoice::Curve, StrategyChoice::Intelligent] {
            let search = capture(&scenario, Baseline::Search, strategy);
            let planner = capture(&scenario, Baseline::Planner, strategy);
            // Measured on other seeds: +0.05 to +0.07 on each (docs/results.md).
            assert!(
                search >= planner + 0.02,
                "{name} {strategy:?}: search {search} against the planner's {planner}"
            );
        }
    }
}

#[test]
fn the_belief_planner_is_the_planner_where_the_belief_predicts_a_line() {
    // A straight evader's track fits a line (straight or an intelligent one yet to react), so
    // the belief planner predicts what the planner predicts and flies exactly as it does;
    // against curving evaders it predicts the sinusoid and catches more (measured on other
    // seeds: +0.04 to +0.05 on paper-4v2 and paper-2v2).
    for (name, scenario) in [
        ("4v2", ScenarioConfig::paper(4, 2)),
        ("2v2", ScenarioConfig::paper(2, 2)),
    ] {
        let straight = capture(&scenario, Baseline::BeliefPlanner, StrategyChoice::Straight);
        assert_eq!(
            straight,
            capture(&scenario, Baseline::Planner, StrategyChoice::Straight),
            "{name}"
        );
        let curve = capture(&scenario, Baseline::BeliefPlanner, StrategyChoice::Curve);
        let planner = capture(&scenario, Baseline::Planner, StrategyChoice::Curve);
        assert!(
            curve >= planner + 0.02,
            "{name}: {curve} against the planner's {planner}"
        );
    }
}
