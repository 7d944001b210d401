//! The `[reward]` section of a scenario (docs/model.md §6, eqs. 31-39): its weights and
//! distances, and the choices of how a capture is credited, what the distance shaping
//! measures, and whose exit a penalty falls on.

use serde::{Deserialize, Serialize};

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
