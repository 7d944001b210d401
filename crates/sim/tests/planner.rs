//! The planning baseline against the interceptor it is built to beat: on the same episodes
//! of every preset's scenario, against the mix of manoeuvres, it captures more.

use pursuit_sim::{evaluate, Baseline, EvalPlan, ScenarioConfig, StrategyChoice};

fn capture(scenario: &ScenarioConfig, baseline: Baseline, strategy: StrategyChoice) -> f64 {
    let plan = EvalPlan::new(200, 11);
    evaluate(scenario, strategy, baseline.policy(11).as_mut(), plan, &mut ())
        .unwrap()
        .capture_rate
}

#[test]
fn the_planner_captures_more_than_the_interceptor_on_the_presets() {
    let mut inward = ScenarioConfig::paper(4, 2);
    // The inward presets: evaders at least 100 m from the edges, heading within 90 degrees of
    // the centre.
    inward.evaders.spawn_margin = 100.0;
    inward.evaders.heading_spread_deg = 90.0;
    for (name, scenario) in [
        ("4v2", ScenarioConfig::paper(4, 2)),
        ("2v2", ScenarioConfig::paper(2, 2)),
        ("4v2-inward", inward),
    ] {
        let planner = capture(&scenario, Baseline::Planner, StrategyChoice::Mix);
        let scripted = capture(&scenario, Baseline::Scripted, StrategyChoice::Mix);
        assert!(
            planner > scripted,
            "{name}: planner {planner} against the interceptor's {scripted}"
        );
    }
}
