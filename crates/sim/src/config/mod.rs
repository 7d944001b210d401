//! The scenario configuration: one TOML file describes a battlefield (docs/model.md §1-6, Table 1).
//!
//! Every value the paper gives comes from Table 1; every value it leaves out has a default
//! chosen in `docs/defaults.md` (docs/model.md §8). Unknown keys and invalid values are rejected with
//! an error naming the key and the value.

use crate::error::ConfigError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod validate;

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

/// Who earns r_final when an evader is captured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CaptureCredit {
    /// Only the pursuer that captured its own evader (the paper's r_final).
    #[serde(rename = "captor")]
    Captor,
    /// Every pursuer assigned to the captured evader: the sub-team shares the capture.
    #[serde(rename = "sub-team")]
    SubTeam,
    /// Every pursuer, for every capture: the whole team shares each outcome, so a pursuer
    /// gains by helping with any evader, not only its allocated one.
    #[serde(rename = "team")]
    Team,
}

/// How r_d turns the distance to the pursuer's evader into a reward.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DistanceShaping {
    /// eq. 32: beta (dis - dis_next), the metres closed this step.
    #[serde(rename = "difference")]
    Difference,
    /// Potential-based (Ng, Harada and Russell 1999; docs/model.md §7b, eq. M9):
    /// gamma_s Phi(s') - Phi(s) with
    /// Phi = -beta dis to the pursuer's evader (0 without one and after a termination), so
    /// the shaping adds the same constant to every policy's discounted return and leaves the
    /// best policy that of the other terms.
    #[serde(rename = "potential")]
    Potential,
}

/// Which evader r_d and r_a measure a pursuer against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShapingTarget {
    /// Its allocated evader (docs/model.md §3), as eqs. 32-33 read.
    #[serde(rename = "allocated")]
    Allocated,
    /// The evader the exit-aware interceptor would chase with it this step: the reachable
    /// evader that would leave the field first (`policy::ExitAwareInterceptor`).
    #[serde(rename = "exit-aware")]
    ExitAware,
}

/// Who pays r_bound when a UAV leaves the field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExitPenaltyScope {
    /// The paper's reading: a pursuer pays for its own exit and for its own evader's.
    #[serde(rename = "own")]
    Own,
    /// Every pursuer pays for every exit (the mission fails for the whole team).
    #[serde(rename = "team")]
    Team,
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

/// One evader manoeuvre (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EvaderStrategy {
    /// Keeps its heading, speed varies (eqs. 9-10).
    Straight,
    /// Sinusoid about its initial heading at constant speed (eqs. 11-15).
    Curve,
    /// Flees perpendicular to the centroid of the pursuers it detects (eqs. 16-19).
    Intelligent,
}

impl EvaderStrategy {
    /// All strategies, in the order used by mix weights.
    pub const ALL: [EvaderStrategy; 3] = [
        EvaderStrategy::Straight,
        EvaderStrategy::Curve,
        EvaderStrategy::Intelligent,
    ];

    /// The lowercase name used in configs and trajectory files.
    pub fn name(self) -> &'static str {
        match self {
            EvaderStrategy::Straight => "straight",
            EvaderStrategy::Curve => "curve",
            EvaderStrategy::Intelligent => "intelligent",
        }
    }
}

/// Which manoeuvre evaders fly: one fixed, or a per-episode random mix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StrategyChoice {
    /// Every evader flies straight.
    Straight,
    /// Every evader flies the curve.
    Curve,
    /// Every evader is intelligent.
    Intelligent,
    /// Each evader draws a manoeuvre each episode with the mix weights.
    Mix,
}

impl StrategyChoice {
    /// Every choice, in the order tables list them (`--strategy all`).
    pub const ALL: [StrategyChoice; 4] = [
        StrategyChoice::Straight,
        StrategyChoice::Curve,
        StrategyChoice::Intelligent,
        StrategyChoice::Mix,
    ];

    /// Parses `straight|curve|intelligent|mix`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "straight" => Some(StrategyChoice::Straight),
            "curve" => Some(StrategyChoice::Curve),
            "intelligent" => Some(StrategyChoice::Intelligent),
            "mix" => Some(StrategyChoice::Mix),
            _ => None,
        }
    }

    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            StrategyChoice::Straight => "straight",
            StrategyChoice::Curve => "curve",
            StrategyChoice::Intelligent => "intelligent",
            StrategyChoice::Mix => "mix",
        }
    }
}

impl std::str::FromStr for StrategyChoice {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        StrategyChoice::parse(s).ok_or_else(|| {
            format!("unknown evader strategy `{s}`: expected straight, curve, intelligent or mix")
        })
    }
}

/// Evader behaviour parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaderStrategyConfig {
    /// `straight`, `curve`, `intelligent` or `mix`.
    pub kind: StrategyChoice,
    /// Mix weights of (straight, curve, intelligent); used when `kind = "mix"`.
    pub mix_weights: [f64; 3],
    /// k_c (m): amplitude and wavelength scale of the curve, offset k_c sin((s - m_c) / k_c).
    pub curve_k: f64,
    /// m_c (m): phase of the curve along the initial heading.
    pub curve_m: f64,
}

/// Advantage rule used by the allocation (docs/model.md §3, docs/model.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AllocationRule {
    /// Eq. 4 as printed: X = C_x - R, the circle's left-most x.
    #[serde(rename = "paper-eq4")]
    PaperEq4,
    /// X = -(|C - P| + R): minus the distance from the pursuer to the circle's far side.
    #[serde(rename = "rotation-invariant")]
    RotationInvariant,
}

impl AllocationRule {
    /// The name used in configs and trajectory headers.
    pub fn name(self) -> &'static str {
        match self {
            AllocationRule::PaperEq4 => "paper-eq4",
            AllocationRule::RotationInvariant => "rotation-invariant",
        }
    }
}

/// Task allocation settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AllocationConfig {
    /// `paper-eq4` or `rotation-invariant`.
    pub rule: AllocationRule,
    /// Run the allocation again among the active evaders after every capture (docs/model.md §3); false
    /// keeps the reset allocation for the whole episode (the earlier rule, for comparison).
    pub reallocate_after_capture: bool,
    /// How the allocation is run again (docs/model.md §3): `exact` (default) solves eqs. 7-8
    /// again over every pursuer and active evader; `local` moves only the pursuers whose evader
    /// left the game (each to its best active evader) and covers an evader left without
    /// pursuers, so its cost grows with the pursuers affected, not n x m (the swarms').
    #[serde(skip_serializing_if = "Reallocation::is_exact")]
    pub reallocation: Reallocation,
}

/// How the allocation is run again after a capture or an exit (`allocation.reallocation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reallocation {
    /// eqs. 7-8 solved again, exactly, over every active pursuer and evader.
    #[default]
    Exact,
    /// Only the affected pursuers move (docs/model.md §3, "Local reallocation").
    Local,
}

impl Reallocation {
    /// The exact rule (then the resolved TOML leaves the key out).
    pub fn is_exact(&self) -> bool {
        *self == Reallocation::Exact
    }
}

/// Reward weights and distances of eqs. 31-39.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// beta of r_d = beta (dis - dis_next), per metre closed.
    pub distance_weight: f64,
    /// gamma_r of r_a = gamma_r cos(phi).
    pub alignment_weight: f64,
    /// r_final when the pursuer captures its evader (paper: +20).
    pub capture_bonus: f64,
    /// r_bound when the pursuer leaves the field (paper: -20), given as a positive magnitude.
    pub exit_penalty: f64,
    /// r_bound for the pursuers assigned to an evader that leaves the field (paper: -20).
    pub evader_exit_penalty: f64,
    /// r_team, once per sub-team when it forms (paper: +10).
    pub team_bonus: f64,
    /// r_danger inside d_danger (paper: -20), given as a positive magnitude.
    pub danger_penalty: f64,
    /// d_danger (m): another pursuer closer than this costs the full danger penalty.
    pub danger_distance: f64,
    /// d_safe (m): beyond it no danger penalty; linear in between.
    pub safe_distance: f64,
    /// `sub-team` (every pursuer on the captured evader earns r_final), `captor` or `team`
    /// (every pursuer earns r_final for every capture).
    pub capture_credit: CaptureCredit,
    /// `team` (every pursuer pays for every exit) or `own` (own exit and own evader's exit).
    pub exit_penalty_scope: ExitPenaltyScope,
    /// Experimental (docs/defaults.md, "Experimental options"): `difference` (eq. 32) or
    /// `potential` (r_d = beta (dis - gamma_s dis_next), potential-based).
    pub distance_shaping: DistanceShaping,
    /// Experimental: gamma_s of the potential-based r_d; keep it the learner's discount.
    pub shaping_discount: f64,
    /// Experimental: `allocated` (eqs. 32-33) or `exit-aware`, the evader r_d and r_a are
    /// measured against.
    pub shaping_target: ShapingTarget,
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

impl Default for EvaderStrategyConfig {
    fn default() -> Self {
        EvaderStrategyConfig {
            kind: StrategyChoice::Mix,
            mix_weights: [1.0, 1.0, 1.0],
            curve_k: 40.0,
            curve_m: 20.0 * PI,
        }
    }
}

impl Default for AllocationConfig {
    fn default() -> Self {
        AllocationConfig {
            rule: AllocationRule::RotationInvariant,
            reallocate_after_capture: true,
            reallocation: Reallocation::Exact,
        }
    }
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig {
            distance_weight: 1.0,
            alignment_weight: 0.1,
            capture_bonus: 20.0,
            exit_penalty: 20.0,
            evader_exit_penalty: 20.0,
            team_bonus: 10.0,
            danger_penalty: 20.0,
            danger_distance: 5.0,
            safe_distance: 15.0,
            capture_credit: CaptureCredit::SubTeam,
            exit_penalty_scope: ExitPenaltyScope::Team,
            distance_shaping: DistanceShaping::Difference,
            shaping_discount: 0.98,
            shaping_target: ShapingTarget::Allocated,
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
