//! The `[duel]` section of a scenario: the two-sided game's rules and the evaders' reward
//! (docs/model.md §9), part of `ScenarioConfig` and used when `evaders.policy = "learned"`.

use serde::{Deserialize, Serialize};

/// The two-sided game (docs/design.md, "The two-sided game"): an evader that leaves the field
/// is caught by the wall, so the evaders must survive inside it until the step limit. Each
/// evader's reward per step is the sum of the terms below (docs/model.md §9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DuelConfig {
    /// Earned at every step the evader ends still in the game.
    pub survive_reward: f64,
    /// Paid (given as a positive magnitude) at the step the evader is captured.
    pub capture_penalty: f64,
    /// Paid (positive magnitude) at the step the evader leaves the field.
    pub exit_penalty: f64,
    /// Per metre the distance to the nearest pursuer grew this step (shaping).
    pub distance_weight: f64,
    /// The wall shield (m; 0: off): an evader this close to a wall cannot turn towards it;
    /// one flying towards it turns away at its full rate and slows (docs/model.md §9).
    pub wall_margin: f64,
}

impl Default for DuelConfig {
    fn default() -> Self {
        // Measured on paper-4v2's scenario with M3DDPG on both sides, 3000 rounds (configs/duel-4v2.toml
        // says why): with 0.1 / 10 / 10 / 0.01 the evaders learn to leave the field and are
        // caught 0.9 of the time; these make staying in worth more than any penalty.
        DuelConfig {
            survive_reward: 1.0,
            capture_penalty: 20.0,
            exit_penalty: 20.0,
            distance_weight: 0.05,
            // Turning a top-speed evader through a right angle moves it at most about 15 m
            // towards a wall (docs/model.md §9); 40 m leaves room for a corner.
            wall_margin: 40.0,
        }
    }
}

impl DuelConfig {
    /// All defaults (then the resolved TOML leaves the section out).
    pub fn is_default(&self) -> bool {
        *self == DuelConfig::default()
    }
}
