//! experiments/seeds.toml, the committed list of every seed and its one role (issue 42), agrees
//! with the defaults the commands use, and no seed has two roles.

use std::collections::BTreeMap;

fn seeds_file() -> toml::Table {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/seeds.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.parse().expect("seeds.toml parses")
}

fn int(table: &toml::Table, section: &str, key: &str) -> u64 {
    table[section][key]
        .as_integer()
        .unwrap_or_else(|| panic!("{section}.{key} is an integer")) as u64
}

#[test]
fn the_defaults_are_the_report_and_development_seeds_of_the_file() {
    let seeds = seeds_file();
    assert_eq!(int(&seeds, "report", "eval_seed"), pursuit_sim::DEFAULT_EVAL_SEED);
    assert_eq!(
        int(&seeds, "report", "episodes"),
        pursuit_sim::DEFAULT_EVAL_EPISODES
    );
    assert_eq!(
        int(&seeds, "development", "eval_seed"),
        pursuit_sim::DEVELOPMENT_EVAL_SEED
    );
}

#[test]
fn no_seed_has_two_roles() {
    let seeds = seeds_file();
    let mut role_of: BTreeMap<u64, String> = BTreeMap::new();
    let mut claim = |seed: u64, role: String| {
        if let Some(other) = role_of.insert(seed, role.clone()) {
            panic!("seed {seed} is both {other} and {role}");
        }
    };
    for (section, table) in &seeds {
        for (key, value) in table.as_table().expect("a section") {
            let values: Vec<u64> = match value {
                toml::Value::Integer(i) if key != "episodes" => vec![*i as u64],
                toml::Value::Array(items) => items.iter().map(|v| v.as_integer().unwrap() as u64).collect(),
                _ => continue,
            };
            for seed in values {
                claim(seed, format!("{section}.{key}"));
            }
        }
    }
    assert!(role_of.contains_key(&pursuit_sim::DEFAULT_EVAL_SEED));
    assert!(role_of.len() >= 14, "every role read: {role_of:?}");
}
