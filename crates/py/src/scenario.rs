//! Building a scenario from Python: a preset file (its `[train]`, `[pso]` and `[mappo]`
//! sections belong to the trainer and are set aside) plus dotted-key overrides, validated by
//! `pursuit_sim` exactly as the binary validates a file and its `--set` items.

use crate::errors::ConfigError;
use pursuit_sim::ScenarioConfig;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};

/// Sections of a preset file that configure training, not the battlefield.
const TRAINER_SECTIONS: [&str; 3] = ["train", "pso", "mappo"];

/// Reads `path` (or starts from the built-in paper 4-vs-2 scenario when `None`), applies the
/// `(dotted key, value)` overrides in order, and validates the result.
pub fn load(path: Option<&str>, overrides: &[(String, Bound<'_, PyAny>)]) -> PyResult<ScenarioConfig> {
    let source = match path {
        Some(p) => format!("config file {p}"),
        None => "the default scenario".to_string(),
    };
    let mut table: toml::Table = match path {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| ConfigError::new_err(format!("cannot read config file {p}: {e}")))?;
            text.parse()
                .map_err(|e: toml::de::Error| ConfigError::new_err(format!("in {source}: {e}")))?
        }
        None => toml::Table::try_from(ScenarioConfig::default()).expect("the default scenario serialises"),
    };
    for section in TRAINER_SECTIONS {
        table.remove(section);
    }
    let mut described = Vec::with_capacity(overrides.len());
    for (key, value) in overrides {
        if TRAINER_SECTIONS.contains(&key.split('.').next().unwrap_or_default()) {
            return Err(ConfigError::new_err(format!(
                "override `{key}`: [train], [pso] and [mappo] configure the trainer (`pursuit train --set`), not the environment"
            )));
        }
        let value = to_toml(value).map_err(|why| ConfigError::new_err(format!("override `{key}`: {why}")))?;
        described.push(format!("{key}={value}"));
        pursuit_sim::overrides::set_key(&mut table, key, value)
            .map_err(|e| ConfigError::new_err(format!("in {source}: {e}")))?;
    }
    ScenarioConfig::from_toml_table(table).map_err(|e| {
        if described.is_empty() {
            ConfigError::new_err(format!("in {source}: {e}"))
        } else {
            ConfigError::new_err(format!("in {source} with {}: {e}", described.join(", ")))
        }
    })
}

/// A Python value as TOML: bool, int, float, str, or a list/tuple of those.
fn to_toml(value: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    // bool before int: Python's bool is an int.
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(
            value.extract::<bool>().map_err(|e| e.to_string())?,
        ));
    }
    if value.is_instance_of::<PyInt>() {
        let v: i64 = value
            .extract()
            .map_err(|_| format!("integer {value} does not fit in 64 bits"))?;
        return Ok(toml::Value::Integer(v));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(
            value.extract::<f64>().map_err(|e| e.to_string())?,
        ));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(
            value.extract::<String>().map_err(|e| e.to_string())?,
        ));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value
            .try_iter()
            .map_err(|e| e.to_string())?
            .collect::<PyResult<_>>()
            .map_err(|e| e.to_string())?;
        return items
            .iter()
            .map(to_toml)
            .collect::<Result<Vec<_>, _>>()
            .map(toml::Value::Array);
    }
    // numpy scalars and other numbers: anything float() accepts.
    if let Ok(v) = value.extract::<f64>() {
        return Ok(toml::Value::Float(v));
    }
    let type_name = value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "value {value} of type {type_name} is not a bool, int, float, str or list"
    ))
}
