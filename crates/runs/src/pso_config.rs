//! The `[pso]` section of a preset: PSO-M3DDPG's swarm (docs/pso.md), validated with errors
//! that name the key and the value.

use crate::error::{Result, RunError};
use serde::{Deserialize, Serialize};

/// The `[pso]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PsoConfig {
    /// Population size K (not in the paper, docs/model.md §8; 5 measured better than 10, docs/pso.md).
    pub population: usize,
    /// Fraction of elites phi kept unchanged each generation (not in the paper, docs/model.md §8: 20 %).
    pub elite_fraction: f64,
    /// Inertia weight w (Clerc and Kennedy, 2002: 0.729).
    pub inertia: f64,
    /// Cognitive coefficient c1 (Clerc and Kennedy: 1.49445).
    pub cognitive: f64,
    /// Social coefficient c2 (Clerc and Kennedy: 1.49445).
    pub social: f64,
    /// Velocity clamp per parameter, as a multiple of the parameters' standard deviation.
    pub velocity_clamp: f64,
    /// Gaussian mutation standard deviation, as a fraction of the parameters' standard deviation.
    pub mutation_std: f64,
    /// Episodes each member flies per generation for its fitness (all members fly the same
    /// seeds; fitness is the mean global return).
    pub fitness_episodes: usize,
    /// Episodes the learner flies per generation with its actors plus exploration noise
    /// (docs/model.md §7, step 5); they enter the buffer and count as training rounds.
    pub learner_episodes: usize,
    /// A personal best older than this many generations is forgotten (replaced by the
    /// member's current position and fitness), and with it any global best it held.
    pub best_max_age: u64,
}

impl Default for PsoConfig {
    fn default() -> Self {
        PsoConfig {
            population: 5,
            elite_fraction: 0.2,
            inertia: 0.729,
            cognitive: 1.49445,
            social: 1.49445,
            velocity_clamp: 0.5,
            mutation_std: 0.02,
            fitness_episodes: 1,
            learner_episodes: 5,
            best_max_age: 10,
        }
    }
}

impl PsoConfig {
    /// Parses a `[pso]` table and validates it.
    pub fn from_table(table: toml::Table) -> Result<Self> {
        let cfg: PsoConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| RunError::Parse(format!("[pso]: {e}")))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        if self.population < 2 {
            return Err(RunError::config(
                "pso.population",
                self.population,
                "must be at least 2",
            ));
        }
        let check = |key: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(RunError::config(
                    key,
                    v,
                    &format!("must be a finite number in [{lo}, {hi}]"),
                ))
            }
        };
        check("pso.elite_fraction", self.elite_fraction, 0.0, 1.0)?;
        check("pso.inertia", self.inertia, 0.0, 2.0)?;
        check("pso.cognitive", self.cognitive, 0.0, 10.0)?;
        check("pso.social", self.social, 0.0, 10.0)?;
        check("pso.velocity_clamp", self.velocity_clamp, 0.0, 100.0)?;
        check("pso.mutation_std", self.mutation_std, 0.0, 10.0)?;
        if self.fitness_episodes == 0 {
            return Err(RunError::config("pso.fitness_episodes", 0, "must be at least 1"));
        }
        if self.best_max_age == 0 {
            return Err(RunError::config("pso.best_max_age", 0, "must be at least 1"));
        }
        Ok(())
    }
}
