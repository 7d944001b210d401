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
