//! Reading a scenario TOML file: the battlefield sections go to `pursuit-sim`; the sections
//! that belong to training (`[train]`, `[pso]`) are set aside for the learners.

use anyhow::{Context, Result};
use pursuit_sim::ScenarioConfig;
use std::path::Path;

/// Top-level sections of a preset that are not part of the scenario.
pub const TRAINING_SECTIONS: [&str; 2] = ["train", "pso"];

/// A preset file's validated scenario (training sections are read by the learners).
pub struct ScenarioFile {
    /// The validated battlefield.
    pub scenario: ScenarioConfig,
}

/// Reads and validates `path`; errors name the file and the offending key and value.
pub fn load(path: &Path) -> Result<ScenarioFile> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read config file {}", path.display()))?;
    parse(&text).with_context(|| format!("in config file {}", path.display()))
}

/// Parses preset text (see [`load`]).
pub fn parse(text: &str) -> Result<ScenarioFile> {
    let mut table: toml::Table = text.parse()?;
    for name in TRAINING_SECTIONS {
        table.remove(name);
    }
    let scenario = ScenarioConfig::from_toml_table(table)?;
    Ok(ScenarioFile { scenario })
}
