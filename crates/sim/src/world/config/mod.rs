//! The scenario configuration: one TOML file describes a battlefield (docs/model.md §1-6, Table 1).
//!
//! Every value the paper gives comes from Table 1; every value it leaves out has a default
//! chosen in `docs/defaults.md` (docs/model.md §8). Unknown keys and invalid values are rejected with
//! an error naming the key and the value.

use crate::error::ConfigError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod allocation_section;
mod reward_section;
mod strategy_section;
mod validate;

pub use allocation_section::{AllocationConfig, AllocationRule, Reallocation};
pub use reward_section::{CaptureCredit, DistanceShaping, ExitPenaltyScope, RewardConfig, ShapingTarget};
pub use strategy_section::{EvaderStrategy, EvaderStrategyConfig, StrategyChoice};

/// Upper bounds of a valid scenario. They keep every state finite over the longest episode
/// (top speed x dt x steps stays below 1e13 m) and the memory of one environment far below a
/// gigabyte (n x n distances, an n x n assignment per reset), and they leave room far beyond
/// the paper's scenarios. docs/design.md lists them with the reasons.
pub mod limits {
    /// Most pursuers, and most evaders, in one scenario.
    pub const MAX_UAVS_PER_SIDE: usize = 2048;
    /// Largest field side W or H (m).
    pub const MAX_FIELD_SIDE: f64 = 1e7;
    /// Most steps per episode.
    pub const MAX_STEPS: u32 = 1_000_000;
    /// Largest time step (s).
    pub const MAX_DT: f64 = 100.0;
    /// Largest speed bound (m/s).
    pub const MAX_SPEED: f64 = 1e4;
    /// Largest magnitude of an acceleration or turn-rate bound (m/s^2, rad/s).
    pub const MAX_ACCELERATION: f64 = 1e4;
    /// Largest radius, margin or distance parameter (m).
    pub const MAX_DISTANCE: f64 = 1e7;
    /// Largest magnitude of a reward weight, bonus or penalty, and of a mix weight.
    pub const MAX_WEIGHT: f64 = 1e9;
}

/// A whole scenario: field, episode, both sides, sensing, evader behaviour, allocation, reward.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// The rectangle [0, W] x [0, H] (docs/model.md §1).
    pub field: FieldConfig,
    /// Time step and step limit.
    pub episode: EpisodeConfig,
    /// The pursuers ("our UAVs").
    pub pursuers: SideConfig,
    /// The evaders ("enemy UAVs").
    pub evaders: SideConfig,
    /// Capture, detection, communication and team radii.
    pub sensing: SensingConfig,
    /// Which manoeuvre the evaders fly (docs/model.md §4).
    pub evader_strategy: EvaderStrategyConfig,
    /// Task allocation at reset and after captures (docs/model.md §3).
    pub allocation: AllocationConfig,
    /// Reward weights and distances (docs/model.md §6, eqs. 31-39).
    pub reward: RewardConfig,
    /// How observations are encoded (docs/model.md §5).
    pub observation: ObservationConfig,
    /// The two-sided game's rules and evader reward, used when `evaders.policy = "learned"`
    /// (docs/design.md, "The two-sided game"); left out of the resolved TOML at its defaults.
    #[serde(skip_serializing_if = "DuelConfig::is_default")]
    pub duel: DuelConfig,
}

/// Who flies a side: the environment's scripted manoeuvres or actions given from outside.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SidePolicy {
    /// The evaders fly `evader_strategy` (docs/model.md §4); the default.
    Scripted,
    /// The evaders take actions from outside (`PursuitEnv::set_evader_actions`) and play the
    /// two-sided game's rules and rewards (`[duel]`).
    Learned,
}

pub use crate::duel::config::DuelConfig;

/// The most evader slots `observation.evader_slots` may ask for.
pub const MAX_EVADER_SLOTS: usize = 16;

/// Observation encoding (docs/model.md §5); both carry the same information (observation.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ObservationEncoding {
    /// Fig. 10's world-frame layout: positions, speeds, angles / pi.
    #[serde(rename = "paper")]
    Paper,
    /// The pursuer's own frame: ranges, cos/sin of bearings, velocities in own frame, wall
    /// distances, presence flags.
    #[serde(rename = "egocentric")]
    Egocentric,
}

impl ObservationEncoding {
    /// The name used in configs.
    pub fn name(self) -> &'static str {
        match self {
            ObservationEncoding::Paper => "paper",
            ObservationEncoding::Egocentric => "egocentric",
        }
    }
}

/// The `[observation]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObservationConfig {
    /// `egocentric` (default, measured in docs/results.md) or `paper`.
    pub encoding: ObservationEncoding,
    /// Evader slots: 0 (default), one for every evader, own evader first, then index order
    /// (docs/model.md §5); K in 1..=16, the own evader and the K - 1 nearest other active evaders,
    /// nearest first, zero-filled when fewer are left. A fixed K keeps the observation's
    /// size and cost per pursuer the same for any m.
    pub evader_slots: usize,
    /// Adds two numbers per evader slot that describe the evader's track since its first
    /// step (docs/model.md §5): its offset from the line it started on, over k_c, and the sine
    /// of its heading's turn from its first heading. Off by default (the paper's observation).
    pub evader_track: bool,
    /// The length (m) the egocentric encoding divides distances by, with every range and wall
    /// distance capped at 2 of it: 0 (default) takes max(W, H) and caps nothing. A fixed
    /// value makes the observation of a local scene the same on any field, so that one policy
    /// flies every swarm size (docs/model.md §5).
    #[serde(skip_serializing_if = "is_zero")]
    pub length_scale: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for ObservationConfig {
    fn default() -> Self {
        ObservationConfig {
            encoding: ObservationEncoding::Egocentric,
            evader_slots: 0,
            evader_track: false,
            length_scale: 0.0,
        }
    }
}

/// The battlefield rectangle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FieldConfig {
    /// Width W in metres (Table 1: 500).
    pub width: f64,
    /// Height H in metres (Table 1: 500).
    pub height: f64,
}

/// Episode timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Step length dt in seconds (not in the paper).
    pub dt: f64,
    /// Steps after which an episode is truncated (not in the paper).
    pub max_steps: u32,
    /// What a UAV's exit from the field does (docs/model.md §1): `paper` (default) ends the
    /// episode as a failure; `swarm` takes that UAV out of the game and the episode goes on.
    #[serde(skip_serializing_if = "ExitRule::is_paper")]
    pub exit_rule: ExitRule,
}

/// What a UAV's exit from the field does (`episode.exit_rule`, docs/model.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExitRule {
    /// The paper's rule: any active UAV outside the field ends the episode as a failure.
    #[default]
    Paper,
    /// Swarm rules: an evader's exit is that evader's escape (it leaves the game, counted as
    /// escaped), a pursuer's exit removes that pursuer; the episode ends when no evader (or no
    /// pursuer) is left in the game, or at the step limit.
    Swarm,
}

impl ExitRule {
    /// The paper's rule (then the resolved TOML leaves the key out).
    pub fn is_paper(&self) -> bool {
        *self == ExitRule::Paper
    }

    /// The name used in configs.
    pub fn name(self) -> &'static str {
        match self {
            ExitRule::Paper => "paper",
            ExitRule::Swarm => "swarm",
        }
    }
}

/// One side's count, limits and spawn region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SideConfig {
    /// Number of UAVs on this side (n pursuers, m evaders, n >= m >= 1).
    pub count: usize,
    /// Speed range [lo, hi] in m/s; the new speed of eq. 2 is clamped to it.
    pub speed_range: [f64; 2],
    /// Linear acceleration range in m/s^2; requested values are clipped to it.
    pub a_v_range: [f64; 2],
    /// Angular acceleration (heading rate) range in rad/s^2; requested values are clipped to it.
    pub a_alpha_range: [f64; 2],
    /// Spawn positions are uniform in the field shrunk by this margin on every side (m).
    pub spawn_margin: f64,
    /// Initial heading = direction to the field centre + uniform(-spread, spread), in degrees;
    /// 180 gives a uniformly random heading.
    pub heading_spread_deg: f64,
    /// Evaders only: `"scripted"` (the default, left out of the resolved TOML) or `"learned"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub policy: Option<SidePolicy>,
}

/// Radii that decide captures, evasion, communication and teams.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingConfig {
    /// Capture radius d_E (m): a pursuer within it of an active evader captures it.
    pub capture_radius: f64,
    /// An intelligent evader reacts to pursuers within this radius (m).
    pub detection_radius: f64,
    /// A pursuer observes other pursuers within this range (m).
    pub comm_range: f64,
    /// A sub-team "forms" (r_team) when all its members are within this radius of their evader (m).
    pub team_radius: f64,
}

impl Default for FieldConfig {
    fn default() -> Self {
        FieldConfig {
            width: 500.0,
            height: 500.0,
        }
    }
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            dt: 1.0,
            max_steps: 300,
            exit_rule: ExitRule::Paper,
        }
    }
}

impl SideConfig {
    /// Table 1 pursuer limits.
    pub fn paper_pursuers(count: usize) -> Self {
        SideConfig {
            count,
            speed_range: [1.0, 2.5],
            a_v_range: [-1.0, 1.0],
            a_alpha_range: [-PI / 6.0, PI / 6.0],
            spawn_margin: 0.0,
            heading_spread_deg: 180.0,
            policy: None,
        }
    }

    /// Table 1 evader limits.
    pub fn paper_evaders(count: usize) -> Self {
        SideConfig {
            speed_range: [2.0, 5.0],
            ..SideConfig::paper_pursuers(count)
        }
    }
}

impl Default for SideConfig {
    fn default() -> Self {
        SideConfig::paper_pursuers(1)
    }
}

impl Default for SensingConfig {
    fn default() -> Self {
        SensingConfig {
            capture_radius: 30.0,
            detection_radius: 100.0,
            comm_range: 250.0,
            team_radius: 60.0,
        }
    }
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        ScenarioConfig::paper(4, 2)
    }
}

impl ScenarioConfig {
    /// The paper's scenario (Table 1 plus the documented defaults) with n pursuers and m evaders.
    pub fn paper(n: usize, m: usize) -> Self {
        ScenarioConfig {
            field: FieldConfig::default(),
            episode: EpisodeConfig::default(),
            pursuers: SideConfig::paper_pursuers(n),
            evaders: SideConfig::paper_evaders(m),
            sensing: SensingConfig::default(),
            evader_strategy: EvaderStrategyConfig::default(),
            allocation: AllocationConfig::default(),
            reward: RewardConfig::default(),
            observation: ObservationConfig::default(),
            duel: DuelConfig::default(),
        }
    }

    /// Parses and validates a TOML scenario.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let config: ScenarioConfig = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// Parses and validates a TOML table (e.g. a file whose other sections belong elsewhere).
    pub fn from_toml_table(table: toml::Table) -> Result<Self, ConfigError> {
        let config: ScenarioConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// The TOML text of this config (round-trips through `from_toml_str`).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("scenario config always serialises")
    }

    /// Number of pursuers n.
    pub fn n_pursuers(&self) -> usize {
        self.pursuers.count
    }

    /// Number of evaders m.
    pub fn n_evaders(&self) -> usize {
        self.evaders.count
    }

    /// The evaders take actions from outside and play the two-sided game (`evaders.policy =
    /// "learned"`).
    pub fn learned_evaders(&self) -> bool {
        self.evaders.policy == Some(SidePolicy::Learned)
    }
}
