//! No input reaches a panic, an abort or a hang: random scenario files (valid and invalid,
//! with extreme finite values, zeros, negatives, NaN and infinities) either fail with an
//! error naming the key or build an environment that, under random actions (NaN, infinite
//! and huge ones included), keeps a finite state inside its limits. Each case is bounded:
//! the limits of `config::limits` keep every episode short enough to step 25 times.

use proptest::prelude::*;
use pursuit_sim::{PursuitEnv, ScenarioConfig, SimError, VecEnv};

/// Every numeric key of a scenario, with whether it holds a count, a float or a float pair.
const FLOAT_KEYS: &[&str] = &[
    "field.width",
    "field.height",
    "episode.dt",
    "pursuers.spawn_margin",
    "pursuers.heading_spread_deg",
    "evaders.spawn_margin",
    "evaders.heading_spread_deg",
    "sensing.capture_radius",
    "sensing.detection_radius",
    "sensing.comm_range",
    "sensing.team_radius",
    "evader_strategy.curve_k",
    "evader_strategy.curve_m",
    "reward.distance_weight",
    "reward.alignment_weight",
    "reward.capture_bonus",
    "reward.exit_penalty",
    "reward.evader_exit_penalty",
    "reward.team_bonus",
    "reward.danger_penalty",
    "reward.danger_distance",
    "reward.safe_distance",
];
const PAIR_KEYS: &[&str] = &[
    "pursuers.speed_range",
    "pursuers.a_v_range",
    "pursuers.a_alpha_range",
    "evaders.speed_range",
    "evaders.a_v_range",
    "evaders.a_alpha_range",
];
const COUNT_KEYS: &[&str] = &["pursuers.count", "evaders.count", "episode.max_steps"];

/// Floats as TOML writes them, ordinary and hostile.
fn float_text() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (0.01f64..1000.0).prop_map(|x| format!("{x:?}")),
        1 => (-1000.0f64..0.0).prop_map(|x| format!("{x:?}")),
        1 => prop::sample::select(vec![
            "0.0", "-0.0", "1e-300", "-1e-300", "1e300", "-1e300", "1.7e308", "nan", "inf", "-inf",
            "1e7", "1e4", "100.0", "1e9", "3.0",
        ])
        .prop_map(str::to_string),
    ]
}

fn count_text() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (1i64..6).prop_map(|x| x.to_string()),
        1 => prop::sample::select(vec!["0", "-1", "64", "513", "100000", "1000001", "9223372036854775807", "2.5", "\"four\""])
            .prop_map(str::to_string),
    ]
}

/// A scenario file: the paper's scenario with a handful of keys replaced.
fn scenario_text() -> impl Strategy<Value = String> {
    let floats = prop::collection::vec((prop::sample::select(FLOAT_KEYS), float_text()), 0..4);
    let pairs = prop::collection::vec(
        (prop::sample::select(PAIR_KEYS), float_text(), float_text()),
        0..3,
    );
    let counts = prop::collection::vec((prop::sample::select(COUNT_KEYS), count_text()), 0..3);
    (floats, pairs, counts).prop_map(|(floats, pairs, counts)| {
        let mut table = toml::Table::try_from(ScenarioConfig::paper(4, 2)).unwrap();
        let mut set = |key: &str, text: String| {
            let (section, name) = key.split_once('.').unwrap();
            let value: toml::Value = format!("v = {text}")
                .parse::<toml::Table>()
                .unwrap()
                .remove("v")
                .unwrap();
            table[section]
                .as_table_mut()
                .unwrap()
                .insert(name.to_string(), value);
        };
        for (key, v) in floats {
            set(key, v);
        }
        for (key, lo, hi) in pairs {
            set(key, format!("[{lo}, {hi}]"));
        }
        for (key, v) in counts {
            set(key, v);
        }
        toml::to_string(&table).unwrap()
    })
}

fn action() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -1.0f32..1.0,
        1 => prop::sample::select(vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e30, f32::MAX, 0.0]),
    ]
}

fn assert_in_limits(env: &PursuitEnv) {
    let sides = [
        (env.pursuers(), env.pursuer_limits()),
        (env.evaders(), env.evader_limits()),
    ];
    for (states, limits) in sides {
        for u in states {
            assert!(u.x.is_finite() && u.y.is_finite(), "{u:?}");
            assert!(
                u.v >= limits.speed[0] && u.v <= limits.speed[1],
                "{u:?} {limits:?}"
            );
            // Spawn headings are not wrapped (UavState says so); stepped ones are.
            assert!(u.heading.abs() <= 2.0 * std::f64::consts::TAU, "{u:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn any_scenario_file_is_refused_by_key_or_steps_finitely(
        text in scenario_text(),
        actions in prop::collection::vec(action(), 25 * 2 * 5),
        seed in any::<u64>(),
    ) {
        let config = match ScenarioConfig::from_toml_str(&text) {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("invalid scenario config: "), "{msg}");
                // Either a named key (`a.b`) or the TOML parser's own message, which names the key.
                prop_assert!(msg.contains('`') || msg.contains("key") || msg.contains("invalid type"), "{msg}");
                prop_assert!(msg.lines().count() <= 8, "{msg}");
                return Ok(());
            }
            Ok(config) => config,
        };
        let mut env = PursuitEnv::new(config.clone()).expect("a parsed config is valid");
        let n = env.n();
        let mut obs = vec![0.0f32; n * env.observation_dim()];
        let mut rewards = vec![0.0f32; n];
        env.reset_into(seed, &mut obs).unwrap();
        assert_in_limits(&env);
        prop_assert!(obs.iter().all(|x| x.is_finite()));
        for chunk in actions.chunks(2 * 5).take(25) {
            let mut a: Vec<f32> = chunk.iter().copied().cycle().take(2 * n).collect();
            if a.iter().any(|x| !x.is_finite()) {
                let before = (env.pursuers().to_vec(), env.evaders().to_vec(), env.t());
                let refused = env.step_into(&a, &mut obs, &mut rewards);
                prop_assert!(matches!(refused, Err(SimError::NonFiniteAction { .. }) | Err(SimError::EpisodeOver)), "{refused:?}");
                prop_assert_eq!(before, (env.pursuers().to_vec(), env.evaders().to_vec(), env.t()));
                for x in a.iter_mut().filter(|x| !x.is_finite()) {
                    *x = 0.0;
                }
            }
            match env.step_into(&a, &mut obs, &mut rewards) {
                Ok(outcome) => {
                    assert_in_limits(&env);
                    prop_assert!(obs.iter().chain(&rewards).all(|x| x.is_finite()), "{obs:?} {rewards:?}");
                    if outcome.is_done() {
                        prop_assert_eq!(env.step_into(&a, &mut obs, &mut rewards), Err(SimError::EpisodeOver));
                        env.reset_into(seed ^ 1, &mut obs).unwrap();
                    }
                }
                Err(e) => prop_assert!(false, "a finite action was refused: {e}"),
            }
        }
        // The batch runs the same scenario.
        let mut batch = VecEnv::new(&config, 3, seed).unwrap();
        batch.step(&vec![0.5; 3 * 2 * n]).unwrap();
        prop_assert!(batch.observations().iter().chain(batch.rewards()).all(|x| x.is_finite()));
    }
}

#[test]
fn documented_limits_are_refused_with_key_value_and_limit() {
    for (key, value, limit) in [
        ("pursuers.count", "100000", "2048"),
        ("field.width", "1e300", "10000000"),
        ("episode.max_steps", "1000001", "1000000"),
        ("episode.dt", "1000.0", "100"),
        ("reward.capture_bonus", "-1e12", "1000000000"),
    ] {
        let (section, name) = key.split_once('.').unwrap();
        let text = format!("[{section}]\n{name} = {value}\n");
        let msg = ScenarioConfig::from_toml_str(&text).unwrap_err().to_string();
        assert!(msg.contains(&format!("`{key}`")) && msg.contains(limit), "{msg}");
    }
}

#[test]
fn the_largest_scenario_builds_and_steps() {
    // The most pursuers (on the spatial index's path), with as many evaders as keeps the
    // reset's assignment (m^2 n) to a test's time.
    let mut config = ScenarioConfig::paper(2048, 256);
    config.field.width = 1e7;
    config.field.height = 1e7;
    config.observation.evader_slots = 4;
    let mut env = PursuitEnv::new(config).unwrap();
    env.reset(1);
    env.step(&vec![[1.0, 1.0]; 2048]).unwrap();
    assert_in_limits(&env);
}

#[test]
fn wrong_buffers_and_bad_batches_are_errors() {
    let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
    let mut short = vec![0.0f32; 3];
    let err = env.reset_into(1, &mut short).unwrap_err();
    assert_eq!(
        err,
        SimError::Length {
            what: "obs",
            expected: 4 * 38,
            got: 3
        }
    );
    let mut obs = vec![0.0f32; 4 * 38];
    env.reset_into(1, &mut obs).unwrap();
    let err = env.step_into(&[0.0; 8], &mut obs, &mut [0.0; 3]).unwrap_err();
    assert_eq!(err.to_string(), "rewards has 3 items, expected 4");
    assert_eq!(env.t(), 0, "a refused step moves nothing");
    let msg = VecEnv::new(&ScenarioConfig::paper(4, 2), 0, 1)
        .err()
        .unwrap()
        .to_string();
    assert!(msg.contains("`batch` = 0"), "{msg}");
    let mut bad = ScenarioConfig::paper(4, 2);
    bad.pursuers.count = 1;
    let msg = VecEnv::new(&bad, 4, 1).err().unwrap().to_string();
    assert!(msg.contains("`pursuers.count` = 1"), "{msg}");
}
