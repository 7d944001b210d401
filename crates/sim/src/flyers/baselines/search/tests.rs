//! The search's tests: the hidden manoeuvres never read, determinism in the state, the
//! local search at swarm size and its budget's refusal, the belief's draws.
use super::*;
use crate::config::ScenarioConfig;
use crate::env::PursuitEnv;

/// A paper-4v2 episode (seed 21) after `steps` steps of the search flying it.
fn flown(steps: usize) -> PursuitEnv {
    let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
    env.reset(21);
    let mut search = Search::new(5);
    let (mut actions, mut obs, mut rewards) =
        (vec![0.0; 8], vec![0.0; 4 * env.observation_dim()], vec![0.0; 4]);
    for _ in 0..steps {
        search.act(&env.view(), &[], &mut actions);
        env.step_into(&actions, &mut obs, &mut rewards).unwrap();
    }
    env
}

/// The view's evader plans with every manoeuvre set to `strategy`, origins kept.
fn relabelled(view: &StateView<'_>, strategy: EvaderStrategy) -> Vec<EvaderPlan> {
    view.plans.iter().map(|p| EvaderPlan { strategy, ..*p }).collect()
}

#[test]
fn swapping_the_hidden_manoeuvres_leaves_every_plan_unchanged() {
    for (steps, mut search) in [0, 1, 6]
        .into_iter()
        .flat_map(|steps| [(steps, Search::new(5)), (steps, Search::belief_planner())])
    {
        let env = flown(steps);
        let view = env.view();
        let mut told = vec![0.0; 8];
        search.act(&view, &[], &mut told);
        // The same track labelled with every other manoeuvre, origins kept.
        for relabel in EvaderStrategy::ALL {
            let plans = relabelled(&view, relabel);
            let relabelled = StateView {
                plans: &plans,
                ..view
            };
            let mut actions = vec![0.0; 8];
            search.act(&relabelled, &[], &mut actions);
            assert_eq!(actions, told, "step {steps}, every evader labelled {relabel:?}");
        }
    }
    // The check can fail: the oracle, which reads the labels, flies otherwise under some.
    let env = flown(6);
    let view = env.view();
    let mut oracle = Search::oracle(5);
    let mut told = vec![0.0; 8];
    oracle.act(&view, &[], &mut told);
    let differs = EvaderStrategy::ALL.into_iter().any(|relabel| {
        let plans = relabelled(&view, relabel);
        let mut actions = vec![0.0; 8];
        oracle.act(
            &StateView {
                plans: &plans,
                ..view
            },
            &[],
            &mut actions,
        );
        actions != told
    });
    assert!(differs, "the oracle should read the labels");
}

#[test]
fn the_same_state_gets_the_same_actions_whatever_came_before() {
    let (early, late) = (flown(2), flown(9));
    let mut search = Search::new(5);
    let (mut first, mut other, mut again) = (vec![0.0; 8], vec![0.0; 8], vec![0.0; 8]);
    search.act(&early.view(), &[], &mut first);
    search.act(&late.view(), &[], &mut other);
    search.act(&early.view(), &[], &mut again);
    assert_eq!(first, again);
    assert_ne!(first, other);
    // Another seed draws other rollouts, but flies the same kind of actions.
    Search::new(6).act(&early.view(), &[], &mut other);
    assert!(other.iter().all(|a| (-1.0..=1.0).contains(a)));
}

/// The shipped swarm preset of `pursuers` pursuers (configs/swarm-*.toml), read as the
/// binary reads it.
fn swarm_preset(name: &str) -> ScenarioConfig {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../configs/{name}.toml"));
    let table: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let scenario: toml::Table = table
        .into_iter()
        .filter(|(k, _)| k != "train" && k != "pso" && k != "mappo")
        .collect();
    ScenarioConfig::from_toml_table(scenario).unwrap()
}

#[test]
fn the_local_search_at_swarm_size_reads_no_hidden_manoeuvre_and_is_deterministic() {
    let mut env = PursuitEnv::new(swarm_preset("swarm-16v8")).unwrap();
    // 16 pursuers: the local search (more pursuers than CANDIDATES).
    assert!(env.view().pursuers().len() > CANDIDATES);
    env.reset(3);
    let n = env.view().pursuers().len();
    let (mut actions, mut obs, mut rewards) = (
        vec![0.0; 2 * n],
        vec![0.0; n * env.observation_dim()],
        vec![0.0; n],
    );
    let mut search = Search::new(5);
    for _ in 0..4 {
        search.act(&env.view(), &[], &mut actions);
        env.step_into(&actions, &mut obs, &mut rewards).unwrap();
    }
    let view = env.view();
    let mut told = vec![0.0; 2 * n];
    search.act(&view, &[], &mut told);
    for relabel in EvaderStrategy::ALL {
        let plans = relabelled(&view, relabel);
        let mut again = vec![0.0; 2 * n];
        Search::new(5).act(
            &StateView {
                plans: &plans,
                ..view
            },
            &[],
            &mut again,
        );
        assert_eq!(again, told, "every evader labelled {relabel:?}");
    }
    // The rollouts change the choice somewhere: the local search is not the belief planner.
    let mut base = vec![0.0; 2 * n];
    Search::belief_planner().act(&view, &[], &mut base);
    let mut differs = false;
    for _ in 0..40 {
        let mut a = vec![0.0; 2 * n];
        let mut b = vec![0.0; 2 * n];
        Search::new(5).act(&env.view(), &[], &mut a);
        Search::belief_planner().act(&env.view(), &[], &mut b);
        differs |= a != b;
        if differs || env.outcome().is_done() {
            break;
        }
        env.step_into(&a, &mut obs, &mut rewards).unwrap();
    }
    assert!(differs, "the local search never departs from its first candidate");
}

#[test]
fn a_scenario_the_search_cannot_finish_is_refused_naming_the_budget() {
    let search = Search::new(1);
    for fine in [
        ScenarioConfig::paper(4, 2),
        swarm_preset("swarm-64v32"),
        swarm_preset("swarm-256v128"),
    ] {
        assert!(
            search.check_budget(&fine).is_ok(),
            "{}",
            search.expected_episode_seconds(&fine)
        );
    }
    let mut huge = swarm_preset("swarm-256v128");
    huge.pursuers.count = 1024;
    huge.evaders.count = 512;
    huge.episode.max_steps = 4800;
    let why = search.check_budget(&huge).unwrap_err();
    assert!(
        why.contains("1024 vs 512") && why.contains("rollouts per candidate") && why.contains("planner"),
        "{why}"
    );
    // The belief planner runs no rollouts: nothing to refuse.
    assert!(Search::belief_planner().check_budget(&huge).is_ok());
}

#[test]
fn a_draw_follows_the_cumulative_belief() {
    let b = [0.5, 0.0, 0.5];
    assert_eq!(draw(&b, 0.0), EvaderStrategy::Straight);
    assert_eq!(draw(&b, 0.49), EvaderStrategy::Straight);
    assert_eq!(draw(&b, 0.5), EvaderStrategy::Intelligent);
    assert_eq!(draw(&[0.0; 3], 0.3), EvaderStrategy::Straight);
    assert_eq!(most_probable(&[0.2, 0.5, 0.3]), Some(EvaderStrategy::Curve));
    assert_eq!(most_probable(&[0.0; 3]), None);
}
