//! Bad scenario configs are refused with an error naming the key and the value; the shipped
//! presets parse and agree with the documented defaults.

use pursuit_sim::{ConfigError, ScenarioConfig};

/// A preset's scenario sections (its `[train]` and `[pso]` belong to the learners).
fn preset(name: &str) -> String {
    let path = format!("{}/../../configs/{name}", env!("CARGO_MANIFEST_DIR"));
    let mut table: toml::Table = std::fs::read_to_string(path)
        .expect("preset exists")
        .parse()
        .unwrap();
    table.remove("train");
    table.remove("pso");
    toml::to_string(&table).unwrap()
}

fn rejected(text: &str) -> String {
    match ScenarioConfig::from_toml_str(text) {
        Ok(_) => panic!("config should be rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn with_key(section: &str, key: &str, value: &str) -> String {
    format!("[{section}]\n{key} = {value}\n")
}

#[test]
fn paper_presets_are_the_documented_defaults() {
    let four = ScenarioConfig::from_toml_str(&preset("paper-4v2.toml")).unwrap();
    assert_eq!(four, ScenarioConfig::paper(4, 2));
    let two = ScenarioConfig::from_toml_str(&preset("paper-2v2.toml")).unwrap();
    assert_eq!(two, ScenarioConfig::paper(2, 2));
}

#[test]
fn inward_variants_differ_only_in_evader_spawning() {
    for (name, n) in [("paper-2v2-inward.toml", 2), ("paper-4v2-inward.toml", 4)] {
        let mut cfg = ScenarioConfig::from_toml_str(&preset(name)).unwrap();
        assert_eq!(cfg.evaders.spawn_margin, 100.0);
        assert_eq!(cfg.evaders.heading_spread_deg, 90.0);
        cfg.evaders.spawn_margin = 0.0;
        cfg.evaders.heading_spread_deg = 180.0;
        assert_eq!(cfg, ScenarioConfig::paper(n, 2), "{name}");
    }
}

#[test]
fn config_round_trips_through_toml() {
    let cfg = ScenarioConfig::paper(3, 2);
    assert_eq!(ScenarioConfig::from_toml_str(&cfg.to_toml_string()).unwrap(), cfg);
}

#[test]
fn unknown_keys_are_named() {
    let msg = rejected("[field]\nwidht = 100.0\n");
    assert!(msg.contains("widht"), "{msg}");
    let msg = rejected("[feild]\nwidth = 100.0\n");
    assert!(msg.contains("feild"), "{msg}");
}

#[test]
fn invalid_values_are_named_with_their_value() {
    let cases = [
        (with_key("episode", "dt", "0.0"), "episode.dt", "0"),
        (with_key("episode", "dt", "-0.5"), "episode.dt", "-0.5"),
        (with_key("episode", "dt", "nan"), "episode.dt", "NaN"),
        (with_key("episode", "max_steps", "0"), "episode.max_steps", "0"),
        (
            with_key("observation", "evader_slots", "17"),
            "observation.evader_slots",
            "17",
        ),
        (with_key("field", "width", "0.0"), "field.width", "0"),
        (with_key("field", "height", "-1.0"), "field.height", "-1"),
        (with_key("pursuers", "count", "1"), "pursuers.count", "1"),
        (with_key("evaders", "count", "0"), "evaders.count", "0"),
        (
            with_key("pursuers", "speed_range", "[3.0, 2.0]"),
            "pursuers.speed_range",
            "[3, 2]",
        ),
        (
            with_key("evaders", "a_v_range", "[1.0, inf]"),
            "evaders.a_v_range[1]",
            "inf",
        ),
        (
            with_key("sensing", "capture_radius", "0.0"),
            "sensing.capture_radius",
            "0",
        ),
        (
            with_key("reward", "safe_distance", "2.0"),
            "reward.safe_distance",
            "2",
        ),
        (
            with_key("reward", "team_bonus", "nan"),
            "reward.team_bonus",
            "NaN",
        ),
        (
            with_key("evaders", "spawn_margin", "300.0"),
            "evaders.spawn_margin",
            "300",
        ),
        (
            with_key("pursuers", "heading_spread_deg", "270.0"),
            "pursuers.heading_spread_deg",
            "270",
        ),
        (
            with_key("evader_strategy", "mix_weights", "[0.0, 0.0, 0.0]"),
            "evader_strategy.mix_weights",
            "[0.0, 0.0, 0.0]",
        ),
        (
            with_key("evader_strategy", "curve_k", "0.0"),
            "evader_strategy.curve_k",
            "0",
        ),
    ];
    for (text, key, value) in cases {
        let msg = rejected(&text);
        assert!(
            msg.contains(&format!("`{key}` = {value}")),
            "expected key {key} and value {value} in: {msg}"
        );
    }
}

#[test]
fn bad_enum_values_are_named() {
    let msg = rejected("[allocation]\nrule = \"greedy\"\n");
    assert!(msg.contains("greedy"), "{msg}");
    let msg = rejected("[evader_strategy]\nkind = \"zigzag\"\n");
    assert!(msg.contains("zigzag"), "{msg}");
    assert!(matches!(
        ScenarioConfig::from_toml_str("[evader_strategy]\nkind = \"zigzag\"\n"),
        Err(ConfigError::Parse(_))
    ));
}
