//! Reading a preset file: the battlefield sections and the training sections (`[train]`,
//! `[pso]`), validated together, with the file named in every error.

use anyhow::{Context, Result};
use pursuit_runs::run_config::RunConfig;
use std::path::Path;

/// Reads and validates `path`; errors name the file and the offending key and value.
pub fn load(path: &Path) -> Result<RunConfig> {
    load_with(path, &[])
}

/// Reads `path`, applies `--set KEY=VALUE` overrides, and validates the result like a file.
pub fn load_with(path: &Path, overrides: &[String]) -> Result<RunConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read config file {}", path.display()))?;
    RunConfig::from_toml_str_with(&text, overrides).with_context(|| {
        if overrides.is_empty() {
            format!("in config file {}", path.display())
        } else {
            format!(
                "in config file {} with --set {}",
                path.display(),
                overrides.join(" --set ")
            )
        }
    })
}
