//! Dotted-key overrides of a TOML config (`pursuers.count=6`), shared by the binary's
//! `--set` and the Python package's keyword arguments so that both spell, parse and validate
//! an override the same way: the override only edits the table, and the table is then
//! validated exactly like a file.

use crate::error::ConfigError;

/// Splits `KEY=VALUE` text into the dotted key and a TOML value. The value is read as TOML
/// (`6`, `1.5`, `true`, `[1, 2]`, `"x"`); anything that is not TOML is taken as a bare string,
/// so `observation.encoding=paper` needs no quotes.
pub fn parse_assignment(item: &str) -> Result<(String, toml::Value), ConfigError> {
    let (key, raw) = item
        .split_once('=')
        .ok_or_else(|| ConfigError::Parse(format!("override `{item}`: expected KEY=VALUE")))?;
    let raw = raw.trim();
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").expect("the table has the key it was parsed with"),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    Ok((key.trim().to_string(), value))
}

/// Sets the dotted `key` (`section.name`, or deeper) to `value` in `table`, creating missing
/// sections. Whether the key exists and the value is allowed is left to the validation that
/// reads the table afterwards, so an override gets the same message as the same line in a file.
pub fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), ConfigError> {
    let bad = |why: &str| ConfigError::Parse(format!("override `{key}`: {why}"));
    let keys: Vec<&str> = key.split('.').collect();
    if keys.iter().any(|k| k.trim().is_empty()) {
        return Err(bad("empty key"));
    }
    let (last, sections) = keys.split_last().expect("split yields at least one item");
    let mut at = table;
    for section in sections {
        let entry = at
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        at = entry
            .as_table_mut()
            .ok_or_else(|| bad(&format!("`{section}` is not a section")))?;
    }
    at.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ScenarioConfig;

    #[test]
    fn an_override_edits_the_table_and_the_file_rules_judge_it() {
        let mut table: toml::Table = "[pursuers]\ncount = 3\n".parse().unwrap();
        let (key, value) = parse_assignment("pursuers.count = 6").unwrap();
        assert_eq!(
            (key.as_str(), &value),
            ("pursuers.count", &toml::Value::Integer(6))
        );
        set_key(&mut table, &key, value).unwrap();
        let (key, value) = parse_assignment("observation.encoding=paper").unwrap();
        assert_eq!(value, toml::Value::String("paper".into()));
        set_key(&mut table, &key, value).unwrap();
        let config = ScenarioConfig::from_toml_table(table.clone()).unwrap();
        assert_eq!(config.pursuers.count, 6);
        assert_eq!(config.observation.encoding, crate::ObservationEncoding::Paper);

        set_key(&mut table, "episode.dt", toml::Value::Float(-1.0)).unwrap();
        let msg = ScenarioConfig::from_toml_table(table).unwrap_err().to_string();
        assert!(msg.contains("`episode.dt` = -1"), "{msg}");

        let msg = parse_assignment("pursuers.count").unwrap_err().to_string();
        assert!(msg.contains("expected KEY=VALUE"), "{msg}");
        let mut table: toml::Table = "[pursuers]\ncount = 3\n".parse().unwrap();
        let msg = set_key(&mut table, "pursuers.count.x", 1.into())
            .unwrap_err()
            .to_string();
        assert!(msg.contains("`count` is not a section"), "{msg}");
        let msg = set_key(&mut table, "pursuers..x", 1.into())
            .unwrap_err()
            .to_string();
        assert!(msg.contains("empty key"), "{msg}");
    }
}
