//! The native half of the `pursuit` Python package: a thin pyo3 layer over `pursuit-sim`
//! and, for trained teams, `pursuit-runs`' readers (no simulation logic lives here). The Python half (`python/pursuit`) builds the
//! PettingZoo `ParallelEnv` and the Gymnasium-style vector env on these classes.

mod env;
mod errors;
mod evaluation;
mod frame;
mod scenario;
mod trained;
mod vector;

use pyo3::prelude::*;

/// The seed of item `index` of a family seeded by `seed` (`pursuit_sim::derive_seed`); the
/// ParallelEnv uses it for the episodes after a seeded reset.
#[pyfunction]
fn derive_seed(seed: u64, index: u64) -> u64 {
    pursuit_sim::derive_seed(seed, index)
}

/// The dotted keys a scenario file has, each with its default value as JSON text (the Python
/// half turns it into a Python value).
#[pyfunction]
fn scenario_keys() -> Vec<(String, String)> {
    // The keys a scripted scenario leaves out of its TOML at their defaults are keys too.
    let mut config = pursuit_sim::ScenarioConfig::default();
    config.evaders.policy = Some(pursuit_sim::SidePolicy::Scripted);
    let mut table = toml::Table::try_from(config).expect("the default scenario serialises");
    let duel =
        toml::Table::try_from(pursuit_sim::DuelConfig::default()).expect("the duel section serialises");
    table.insert("duel".into(), toml::Value::Table(duel));
    let mut keys = Vec::new();
    for (section, value) in table {
        match value {
            toml::Value::Table(inner) => {
                for (key, v) in inner {
                    keys.push((format!("{section}.{key}"), json_text(&v)));
                }
            }
            other => keys.push((section, json_text(&other))),
        }
    }
    keys
}

fn json_text(value: &toml::Value) -> String {
    serde_json::to_string(value).expect("a scenario value is JSON")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::Env>()?;
    m.add_class::<vector::VectorEnv>()?;
    m.add_function(wrap_pyfunction!(derive_seed, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_keys, m)?)?;
    m.add_function(wrap_pyfunction!(evaluation::evaluate, m)?)?;
    m.add_class::<trained::RunActor>()?;
    // The evaluating commands' defaults (experiments/seeds.toml's report seed), so that
    // `pursuit.evaluate` with its defaults meets `pursuit eval`'s episodes.
    m.add("DEFAULT_EVAL_SEED", pursuit_sim::DEFAULT_EVAL_SEED)?;
    m.add("DEFAULT_EVAL_EPISODES", pursuit_sim::DEFAULT_EVAL_EPISODES)?;
    m.add_function(wrap_pyfunction!(trained::league_state, m)?)?;
    m.add("ConfigError", m.py().get_type::<errors::ConfigError>())?;
    m.add("ActionError", m.py().get_type::<errors::ActionError>())?;
    m.add("EpisodeOverError", m.py().get_type::<errors::EpisodeOverError>())?;
    Ok(())
}
