//! The `[allocation]` section of a scenario (docs/model.md §3): the advantage rule, and when
//! and how the pursuers are allocated again.

use serde::{Deserialize, Serialize};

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

impl Default for AllocationConfig {
    fn default() -> Self {
        AllocationConfig {
            rule: AllocationRule::RotationInvariant,
            reallocate_after_capture: true,
            reallocation: Reallocation::Exact,
        }
    }
}
