//! Pursuer rewards (docs/model.md §6, eqs. 31-39), every term kept apart so the step info can report it.

use crate::config::RewardConfig;
use crate::dynamics::UavState;
use serde::Serialize;

/// The terms of r_i for one pursuer and one step; `total()` is r_i (eq. 31).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct RewardTerms {
    /// r_d = beta (dis - dis_next) (eq. 32).
    pub distance: f64,
    /// r_a = gamma_r cos(phi) (eq. 33).
    pub alignment: f64,
    /// r_final: capture bonus (eq. 34).
    pub capture: f64,
    /// r_bound: own exit and own evader's exit penalties (eqs. 35-36).
    pub boundary: f64,
    /// r_team: team formation bonus (eq. 37).
    pub team: f64,
    /// r_danger: proximity penalty (eqs. 38-39).
    pub danger: f64,
}

impl RewardTerms {
    /// r_i = r_d + r_a + r_final + r_bound + r_team + r_danger (eq. 31).
    pub fn total(&self) -> f64 {
        self.distance + self.alignment + self.capture + self.boundary + self.team + self.danger
    }
}

/// r_d (eq. 32): the distance to the evader closed this step, times beta.
pub(crate) fn distance_term(cfg: &RewardConfig, dis: f64, dis_next: f64) -> f64 {
    cfg.distance_weight * (dis - dis_next)
}

/// r_a (eq. 33): gamma_r cos(phi), phi the angle between the pursuer's velocity and the line
/// from it to its evader; `direction` is (sin, cos) of the pursuer's heading, the velocity's
/// direction under eq. 2. Zero when the two coincide in position.
pub(crate) fn alignment_term(
    cfg: &RewardConfig,
    direction: (f64, f64),
    pursuer: &UavState,
    evader: &UavState,
) -> f64 {
    let (dx, dy) = (evader.x - pursuer.x, evader.y - pursuer.y);
    let d = (dx * dx + dy * dy).sqrt();
    if d == 0.0 {
        return 0.0;
    }
    let (sin, cos) = direction;
    cfg.alignment_weight * (cos * dx + sin * dy) / d
}

/// r_danger (eqs. 38-39) from the distance to the nearest other pursuer: the full penalty
/// within d_danger, falling linearly to 0 at d_safe, 0 beyond (docs/model.md §8: a penalty, not the
/// printed bonus).
pub(crate) fn danger_term(cfg: &RewardConfig, nearest: f64) -> f64 {
    if nearest <= cfg.danger_distance {
        -cfg.danger_penalty
    } else if nearest < cfg.safe_distance {
        -cfg.danger_penalty * (cfg.safe_distance - nearest) / (cfg.safe_distance - cfg.danger_distance)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_term_rewards_closing_in() {
        let cfg = RewardConfig {
            distance_weight: 0.5,
            ..RewardConfig::default()
        };
        assert_eq!(distance_term(&cfg, 100.0, 97.0), 1.5);
        assert_eq!(distance_term(&cfg, 100.0, 102.0), -1.0);
    }

    #[test]
    fn alignment_term_is_cosine_of_bearing_error() {
        let cfg = RewardConfig {
            alignment_weight: 2.0,
            ..RewardConfig::default()
        };
        let p = UavState {
            x: 0.0,
            y: 0.0,
            v: 1.0,
            heading: 0.0,
        };
        let dir = p.heading.sin_cos();
        let ahead = UavState { x: 10.0, y: 0.0, ..p };
        let side = UavState { x: 0.0, y: 10.0, ..p };
        let diag = UavState {
            x: 10.0,
            y: 10.0,
            ..p
        };
        assert!((alignment_term(&cfg, dir, &p, &ahead) - 2.0).abs() < 1e-12);
        assert!(alignment_term(&cfg, dir, &p, &side).abs() < 1e-12);
        assert!((alignment_term(&cfg, dir, &p, &diag) - 2.0 * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
    }

    #[test]
    fn danger_term_is_full_inside_linear_between_zero_beyond() {
        let cfg = RewardConfig {
            danger_penalty: 20.0,
            danger_distance: 5.0,
            safe_distance: 15.0,
            ..RewardConfig::default()
        };
        assert_eq!(danger_term(&cfg, 2.0), -20.0);
        assert_eq!(danger_term(&cfg, 5.0), -20.0);
        assert_eq!(danger_term(&cfg, 10.0), -10.0);
        assert_eq!(danger_term(&cfg, 12.5), -5.0);
        assert_eq!(danger_term(&cfg, 15.0), 0.0);
        assert_eq!(danger_term(&cfg, 100.0), 0.0);
        let sharp = RewardConfig {
            danger_distance: 5.0,
            safe_distance: 5.0,
            ..cfg
        };
        assert_eq!(danger_term(&sharp, 5.0), -20.0);
        assert_eq!(danger_term(&sharp, 5.0001), 0.0);
    }
}
