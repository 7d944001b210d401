//! The `[evader_strategy]` section of a scenario (docs/model.md §4): which manoeuvre the
//! evaders fly, and the mix's weights.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
