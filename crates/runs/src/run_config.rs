//! A whole preset file: the battlefield sections (for `pursuit-sim`) and the training
//! sections (`[train]`, `[pso]`), parsed and validated together and written back resolved.

use crate::config::TrainConfig;
use crate::config::{MappoConfig, PsoConfig};
use crate::error::{Result, RunError};
use pursuit_sim::{DistanceShaping, ScenarioConfig};

/// A preset: scenario, training and swarm settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// The battlefield.
    pub scenario: ScenarioConfig,
    /// `[train]` (defaults when absent).
    pub train: TrainConfig,
    /// `[pso]` (defaults when absent).
    pub pso: PsoConfig,
    /// `[mappo]` (defaults when absent).
    pub mappo: MappoConfig,
}

impl RunConfig {
    /// Parses and validates preset text; errors name the key and the value.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        Self::from_toml_str_with(text, &[])
    }

    /// Parses preset text, sets each `section.key = value` override (the value in TOML
    /// syntax; a bare word is a string), then validates the whole exactly as a file.
    pub fn from_toml_str_with(text: &str, overrides: &[String]) -> Result<Self> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| RunError::Parse(e.to_string()))?;
        for item in overrides {
            apply_override(&mut table, item)?;
        }
        let take = |table: &mut toml::Table, name: &str| -> Result<toml::Table> {
            match table.remove(name) {
                None => Ok(toml::Table::new()),
                Some(toml::Value::Table(t)) => Ok(t),
                Some(other) => Err(RunError::config(name, other, "must be a table ([section])")),
            }
        };
        let train = TrainConfig::from_table(take(&mut table, "train")?)?;
        let pso = PsoConfig::from_table(take(&mut table, "pso")?)?;
        let mappo = MappoConfig::from_table(take(&mut table, "mappo")?)?;
        let scenario = ScenarioConfig::from_toml_table(table)?;
        let reward = &scenario.reward;
        if reward.distance_shaping == DistanceShaping::Potential && reward.shaping_discount != train.gamma {
            // Potential-based shaping leaves the best policy alone only under the discount
            // the learner uses.
            return Err(RunError::config(
                "reward.shaping_discount",
                reward.shaping_discount,
                &format!(
                    "must equal train.gamma ({}) when reward.distance_shaping = \"potential\"",
                    train.gamma
                ),
            ));
        }
        Ok(RunConfig {
            scenario,
            train,
            pso,
            mappo,
        })
    }

    /// The resolved preset as TOML (every value spelled out; parses back to `self`).
    pub fn to_toml_string(&self) -> String {
        let mut table = toml::Table::try_from(&self.scenario).expect("scenario serialises");
        table.insert(
            "train".into(),
            toml::Value::try_from(&self.train).expect("train serialises"),
        );
        table.insert(
            "pso".into(),
            toml::Value::try_from(&self.pso).expect("pso serialises"),
        );
        table.insert(
            "mappo".into(),
            toml::Value::try_from(&self.mappo).expect("mappo serialises"),
        );
        toml::to_string(&table).expect("config serialises")
    }
}

/// Sets one `a.b.c=value` override in `table` (the rules are `pursuit_sim::overrides`),
/// naming the `--set` item in any error.
fn apply_override(table: &mut toml::Table, item: &str) -> Result<()> {
    let bad = |e: pursuit_sim::ConfigError| {
        let why = match e {
            pursuit_sim::ConfigError::Parse(msg) => msg,
            other => other.to_string(),
        };
        RunError::Parse(format!("--set `{item}`: {why}"))
    };
    let (key, value) = pursuit_sim::overrides::parse_assignment(item).map_err(bad)?;
    pursuit_sim::overrides::set_key(table, &key, value).map_err(bad)
}

#[cfg(test)]
mod tests {
    #[test]
    fn overrides_set_values_create_sections_and_are_validated() {
        let text = "[pursuers]\ncount = 3\n[train]\nactor_lr = 0.005\n";
        let set = |items: &[&str]| {
            let items: Vec<String> = items.iter().map(|s| s.to_string()).collect();
            RunConfig::from_toml_str_with(text, &items)
        };
        let cfg = set(&[
            "train.actor_lr=0.001",
            "observation.encoding=paper",
            "pursuers.count = 6",
        ])
        .unwrap();
        assert_eq!(cfg.train.actor_lr, 0.001);
        assert_eq!(cfg.scenario.pursuers.count, 6);
        assert_eq!(
            cfg.scenario.observation.encoding,
            pursuit_sim::ObservationEncoding::Paper
        );
        let msg = set(&["train.gamma=1.5"]).unwrap_err().to_string();
        assert!(msg.contains("`train.gamma` = 1.5"), "{msg}");
        let msg = set(&["train.no_such_key=1"]).unwrap_err().to_string();
        assert!(msg.contains("no_such_key"), "{msg}");
        let msg = set(&["train.actor_lr"]).unwrap_err().to_string();
        assert!(msg.contains("expected KEY=VALUE"), "{msg}");
        let msg = set(&["pursuers.count.x=1"]).unwrap_err().to_string();
        assert!(msg.contains("not a section"), "{msg}");
    }

    #[test]
    fn potential_shaping_must_use_the_learners_discount() {
        let text = "[reward]\ndistance_shaping = \"potential\"\n[train]\ngamma = 0.98\n";
        let cfg = RunConfig::from_toml_str(text).unwrap();
        assert_eq!(cfg.scenario.reward.shaping_discount, 0.98);
        let msg = RunConfig::from_toml_str_with(text, &["train.gamma=0.99".to_string()])
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("reward.shaping_discount") && msg.contains("train.gamma (0.99)"),
            "{msg}"
        );
        // The difference form does not use it.
        let text = "[reward]\nshaping_discount = 0.5\n";
        assert!(RunConfig::from_toml_str(text).is_ok());
        let msg = RunConfig::from_toml_str("[reward]\nshaping_discount = 1.5\n")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("must be at most 1"), "{msg}");
    }

    use super::*;

    #[test]
    fn round_trips_and_defaults_missing_sections() {
        let cfg = RunConfig::from_toml_str("[pursuers]\ncount = 3\n").unwrap();
        assert_eq!(cfg.train, TrainConfig::default());
        assert_eq!(cfg.scenario.n_pursuers(), 3);
        assert_eq!(RunConfig::from_toml_str(&cfg.to_toml_string()).unwrap(), cfg);
    }

    #[test]
    fn presets_carry_the_default_training_sections() {
        for name in ["paper-2v2", "paper-4v2", "paper-2v2-inward", "paper-4v2-inward"] {
            let path = format!("{}/../../configs/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let cfg = RunConfig::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
            assert_eq!(cfg.train, TrainConfig::default(), "{name}");
            assert_eq!(cfg.pso, PsoConfig::default(), "{name}");
        }
    }

    #[test]
    fn errors_name_the_section_key() {
        let msg = RunConfig::from_toml_str("[train]\nepisodes = 0\n")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("`train.episodes` = 0"), "{msg}");
        let msg = RunConfig::from_toml_str("train = 3\n").unwrap_err().to_string();
        assert!(msg.contains("`train` = 3"), "{msg}");
    }
}
